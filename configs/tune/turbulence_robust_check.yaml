# The gains turbulence_robust.yaml found, against the paper's, on 20 fresh
# realisations of the turbulence (seeds 101..120, none of the 8 tuned on),
# paired: both fly the same 20. The tuned z gains are best.yaml's from
#   build/quadsim tune configs/tune/turbulence_robust.yaml -j 2
# and the comparison
#   build/quadsim sweep configs/tune/turbulence_robust_check.yaml --metrics-only -j 2
# writes paired.csv: per metric, the mean per-seed difference tuned - paper with
# its 95 % interval. The first `controller` value (the paper's) is the baseline.
base: ../beyond/dryden_helix.yaml
set: {simulation.duration: 5.0}
grid:
  controller:
    - {lambda: 1.0, k1: 1.0, k2: 1.0}
    - {lambda: {default: 1.0, z: 3.169832317514393}, k1: {default: 1.0, z: 2.3701161102877384},
       k2: {default: 1.0, z: 1.0350986840473804}}
  seed: [101, 102, 103, 104, 105, 106, 107, 108, 109, 110,
         111, 112, 113, 114, 115, 116, 117, 118, 119, 120]
statistics: {paired: controller}

# scripts/bench.sh's Monte Carlo row: configs/beyond/dryden_helix.yaml (the
# paper's helix in Dryden turbulence, 15 s) at 64 seeds, each one realisation
# of the turbulence; one structure, so in batches of the widest lanes the CPU runs.
#
#   build/quadsim sweep configs/sweeps/bench_dryden_seeds.yaml --metrics-only -j 1
base: ../beyond/dryden_helix.yaml
seeds: 64

#!/usr/bin/env bash
# Builds the Debian packages (CPack) from build/ and checks them:
#  - lintian, Debian's package checker, on both: any error fails, and so does any
#    warning that the package's lintian overrides do not cover; each override in
#    /usr/share/lintian/overrides/<package> needs a comment line above it that
#    gives the reason;
#  - installs them with apt-get, then: `man quadsim` finds the installed man page
#    and it documents every option of every subcommand; bash-completion loads the
#    installed completion and it completes (tests/packaging/check_completion.sh);
#    the installed quadsim runs /usr/share/quadsim/configs/case3.yaml (checked
#    against the golden table); /usr/share/quadsim/examples builds against the
#    installed quadsim-dev and runs;
#  - removes both packages again.
# Root only; refuses to run when a quadsim package is already installed, so that
# the machine ends as it began.
#
#   scripts/check_deb.sh            (after scripts/setup.sh)
#   BUILD_DIR=other scripts/check_deb.sh
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
build_dir=${BUILD_DIR:-build}
fail() { echo "check_deb: $*" >&2; exit 1; }

[[ $(id -u) -eq 0 ]] || fail "apt-get install needs root"
for package in quadsim quadsim-dev; do
  if dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q 'install ok installed'; then
    fail "$package is already installed; remove it first (apt-get remove -y $package)"
  fi
done
for tool in lintian man; do
  command -v "$tool" >/dev/null || fail "$tool is missing: scripts/setup.sh installs it"
done

rm -f "$build_dir"/quadsim_*.deb "$build_dir"/quadsim-dev_*.deb
cmake --build "$build_dir" -j "$(nproc)" --target package
runtime_deb=$(echo "$build_dir"/quadsim_*.deb) dev_deb=$(echo "$build_dir"/quadsim-dev_*.deb)
[[ -f $runtime_deb && -f $dev_deb ]] || fail "CPack did not make quadsim_*.deb and quadsim-dev_*.deb"
# apt-get takes a file for a package name only when the path holds a slash.
runtime_deb=$(realpath "$runtime_deb") dev_deb=$(realpath "$dev_deb")
dpkg-deb -f "$runtime_deb" Package Version Architecture Depends
dpkg-deb -f "$dev_deb" Package Depends

work=$(mktemp -d /tmp/quadsim-deb-test.XXXXXX)
remove() {
  DEBIAN_FRONTEND=noninteractive apt-get remove -y -qq quadsim-dev quadsim >/dev/null || true
  rm -rf "$work"
}
trap remove EXIT

# lintian: overridden tags are listed as O: with their reasons (N:), and any
# E: or W: line fails. (With --show-overrides, lintian's own --fail-on counts
# the overridden tags too.)
for deb in "$runtime_deb" "$dev_deb"; do
  package=$(dpkg-deb -f "$deb" Package)
  echo "check_deb: lintian $(basename "$deb")"
  lintian --fail-on none --show-overrides "$deb" 2>&1 | sed '/^running with root privileges/d' |
    tee "$work/lintian.txt"
  if grep -q '^[EW]: ' "$work/lintian.txt"; then
    fail "lintian: errors or warnings without an override in $(basename "$deb")"
  fi
  echo "check_deb: lintian: 0 errors, 0 warnings, $(grep -c '^O: ' "$work/lintian.txt") overridden"
  overrides=$work/$package.overrides
  dpkg-deb --fsys-tarfile "$deb" | tar -xO "./usr/share/lintian/overrides/$package" >"$overrides" 2>/dev/null ||
    : >"$overrides"
  awk -v file="/usr/share/lintian/overrides/$package" '
    /^[[:space:]]*$/ { comment = 0; next }
    /^#/ { comment = 1; next }
    !comment { printf "check_deb: %s: override without a comment above it: %s\n", file, $0; bad = 1 }
    { comment = 0 }
    END { exit bad }' "$overrides" || fail "lintian overrides need their reasons"
done

# Docker's and other minimal images tell dpkg to leave /usr/share/man out
# (path-exclude in /etc/dpkg/dpkg.cfg.d/); the man page is then included by name,
# as an administrator of such an image would.
dpkg_options=()
if grep -hqs '^path-exclude=/usr/share/man' /etc/dpkg/dpkg.cfg.d/*; then
  echo "check_deb: dpkg excludes /usr/share/man here; including quadsim.1.gz by --path-include"
  dpkg_options=(-o "DPkg::Options::=--path-include=/usr/share/man/man1/quadsim.1.gz")
fi

export DEBIAN_FRONTEND=noninteractive
apt-get install -y -qq "${dpkg_options[@]}" "$runtime_deb" >/dev/null
[[ $(command -v quadsim) == /usr/bin/quadsim ]] || fail "quadsim on PATH is $(command -v quadsim)"
quadsim --version

man_page=$(man -w quadsim) || fail "man -w quadsim finds no page"
[[ $man_page == /usr/share/man/man1/quadsim.1.gz ]] || fail "man -w quadsim is $man_page"
MANPAGER=cat MANWIDTH=80 man quadsim 2>/dev/null | grep -q '^EXIT STATUS' ||
  fail "man quadsim shows no EXIT STATUS section"
gzip -dc "$man_page" >"$work/quadsim.1"
/usr/bin/python3 tests/packaging/check_man_page.py /usr/bin/quadsim "$work/quadsim.1"

completion=/usr/share/bash-completion/completions/quadsim
[[ -f $completion ]] || fail "$completion is not installed"
# bash-completion finds it by the command's name, as at a prompt.
bash -c 'source /usr/share/bash-completion/bash_completion && __load_completion quadsim &&
         complete -p quadsim' | grep -q -- '-F _quadsim quadsim$' ||
  fail "bash-completion does not load $completion for quadsim"
bash tests/packaging/check_completion.sh /usr/bin/quadsim "$completion" "$work/completion"

status=0
(cd "$work" && quadsim /usr/share/quadsim/configs/case3.yaml -o "$work/case3.h5" >/dev/null) || status=$?
[[ $status -eq 0 ]] || fail "quadsim /usr/share/quadsim/configs/case3.yaml exited $status"
quadsim check "$work/case3.h5" tests/golden/case3.csv

# `quadsim tune` runs in /usr/libexec/quadsim/quadsim-tune: a short search of the
# installed case 3 reaches it and writes its best candidate.
[[ -x /usr/libexec/quadsim/quadsim-tune ]] || fail "/usr/libexec/quadsim/quadsim-tune is not installed"
cat >"$work/tune.yaml" <<'EOF'
base: /usr/share/quadsim/configs/case3.yaml
set: {simulation.duration: 0.05}
parameters: {controller.k1: [0.5, 2.0]}
objective: tracking.z.ISE
algorithm: {name: cmaes, population: 8, generations: 1, seed: 1}
EOF
quadsim tune "$work/tune.yaml" -o "$work/tune" -q || fail "quadsim tune exited $?"
quadsim run "$work/tune/best.yaml" -q --no-trajectory -o "$work/best.h5" ||
  fail "quadsim run of the tune's best.yaml exited $?"

# The library package: the examples against /usr alone.
apt-get install -y -qq "$dev_deb" >/dev/null
cmake -S /usr/share/quadsim/examples -B "$work/examples" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF >/dev/null
grep -qx 'quadsim_DIR:PATH=/usr/lib/cmake/quadsim' "$work/examples/CMakeCache.txt" ||
  fail "find_package(quadsim) did not find /usr/lib/cmake/quadsim"
cmake --build "$work/examples" -j "$(nproc)" >/dev/null
"$work/examples/case2_gain"
"$work/examples/yaml_to_hdf5" /usr/share/quadsim/configs/case4.yaml "$work/case4.h5" >/dev/null
"$work/examples/batch_k1_grid" /usr/share/quadsim/configs/case3.yaml >/dev/null
quadsim check "$work/case4.h5" tests/golden/case4.csv

trap - EXIT
remove
for package in quadsim quadsim-dev; do
  if dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q 'install ok installed'; then
    fail "$package is still installed"
  fi
done
[[ ! -e /usr/bin/quadsim ]] || fail "/usr/bin/quadsim is still there"
echo "check_deb: ok"

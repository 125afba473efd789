#!/usr/bin/env bash
# The bash completion as a user at a prompt sees it, through bash-completion:
#
#   check_completion.sh QUADSIM COMPLETION_FILE WORK_DIR
#
# `quadsim sw<TAB>` completes to sweep, `quadsim run --fo<TAB>` to --format, a
# scenario argument to the .yaml files (and folders) but not to other files, a
# result argument to .h5; and for every subcommand the binary has, `quadsim CMD
# -<TAB>` offers exactly the options `quadsim CMD --help` prints.
set -uo pipefail
quadsim=$1 completion=$2 work=$3
bash_completion=/usr/share/bash-completion/bash_completion
[[ -r $bash_completion ]] || { echo "check_completion: $bash_completion missing (package bash-completion)" >&2; exit 1; }
# shellcheck source=/dev/null
source "$bash_completion"
# shellcheck source=/dev/null
source "$completion"

failures=0
fail() { echo "check_completion: $*" >&2; failures=$((failures + 1)); }

# The sorted candidates for the command line "$@", the last word being the one
# under the cursor.
complete_line() {
  COMP_WORDS=("$@")
  COMP_CWORD=$((${#COMP_WORDS[@]} - 1))
  COMP_LINE="$*"
  COMP_POINT=${#COMP_LINE}
  COMPREPLY=()
  _quadsim quadsim "${COMP_WORDS[COMP_CWORD]}" "${COMP_WORDS[COMP_CWORD - 1]}"
  printf '%s\n' "${COMPREPLY[@]}" | sort
}

expect() {  # expect "EXPECTED (newline-separated)" WORD...
  local expected=$1 got
  shift
  got=$(complete_line "$@")
  [[ $got == "$expected" ]] || fail "'$*<TAB>': expected [${expected//$'\n'/ }], got [${got//$'\n'/ }]"
}

rm -rf "$work" && mkdir -p "$work/folder" && cd "$work" || exit 1
touch case.yaml notes.txt result.h5 golden.csv

expect sweep quadsim sw
expect --format quadsim run --fo
expect $'case.yaml\nfolder' quadsim run ""
expect case.yaml quadsim ca
expect $'case.yaml\nfolder' quadsim sweep ""
expect $'folder\nresult.h5' quadsim metrics ""
expect $'folder\ngolden.csv' quadsim check result.h5 ""
expect $'csv\njson\ntable' quadsim case.yaml --format ""
expect $'1\n2\n4\n8' quadsim sweep --lanes ""

# Every option each subcommand's --help prints, and no other.
subcommands=$("$quadsim" --help | awk '/^Subcommands:/ { inside = 1; next } /^[^ ]/ { inside = 0 } inside { print $1 }')
[[ -n $subcommands ]] || fail "$quadsim --help lists no subcommands"
for command in $subcommands; do
  printed=$("$quadsim" "$command" --help |
    awk '/^Options:/ { inside = 1; next } /^[^ ]/ { inside = 0 } inside && $1 ~ /^-/ { print $1 }' |
    tr ',' '\n' | sort)
  expect "$printed" quadsim "$command" -
done

echo "check_completion: $(wc -w <<<"$subcommands") subcommands, $failures failures"
((failures == 0))

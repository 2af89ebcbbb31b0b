#!/usr/bin/env bash
# completion.sh - the shell completion `humpdyn --completion bash|zsh` writes
# (cmake/docs.cmake installs it), driven as the shells drive it:
#   bash: the script is sourced and its function called with COMP_WORDS / COMP_CWORD set
#         as bash sets them (a word split at '=' as COMP_WORDBREAKS does, or not);
#   zsh:  `zsh -n`, loading under compinit with nothing on stderr, then real completion
#         in an interactive zsh on a pseudo-terminal (zsh/zpty): the line is typed, TAB
#         pressed, and the matches collected (compadd wrapped to print them).
# Compares against what the help says: the commands of `humpdyn --help` (and the help
# topics: `humpdyn help <TAB>` offers the commands and config), the options `humpdyn CMD
# --help` names (its own ones with their help, and the common ones: exactly those, so an
# option of one command is not offered for another), the values of a metavar a|b|c, the
# config keys of `humpdyn help config` with their options' metavars and their "one of ..."
# values (--param's names among them), and files in a directory made here. Also: the
# scripts built beside the binary ($(dirname $HUMPDYN)/completion) are those the binary
# writes now, and bad use of --completion is one error line and exit 2.
source "$(dirname "$0")/lib.bash"

d=$TMPROOT

# ---- generation ----------------------------------------------------------------------
for sh in bash zsh; do
  rc=0
  "$HUMPDYN" --completion "$sh" >"$d/completion.$sh" 2>"$d/err" || rc=$?
  check "--completion $sh exits 0, nothing on stderr" test "$rc" -eq 0 -a ! -s "$d/err"
done
built=$(dirname "$HUMPDYN")/completion
if [ -d "$built" ]; then
  check "built bash script is what the binary writes" cmp -s "$d/completion.bash" "$built/humpdyn"
  check "built zsh script is what the binary writes" cmp -s "$d/completion.zsh" "$built/_humpdyn"
else
  echo "note: no $built (HUMPDYN_DOCS=OFF?): only the scripts the binary writes are checked"
fi
for args in "--completion fish" "--completion" "--completion bash zsh"; do
  rc=0
  # shellcheck disable=SC2086
  "$HUMPDYN" $args >"$d/out" 2>"$d/err" || rc=$?
  check "humpdyn $args: exit 2, one error line, no output" \
    test "$rc" -eq 2 -a "$(wc -l <"$d/err")" -eq 1 -a ! -s "$d/out"
done

# ---- what the help says ----------------------------------------------------------------
"$HUMPDYN" --help >"$d/help"
mapfile -t commands < <(awk '/^Commands:/ { s = 1; next } s && /^$/ { s = 0 } s { print $1 }' "$d/help")
check "--help lists commands (${#commands[@]})" test "${#commands[@]}" -ge 10
for c in "${commands[@]}"; do
  "$HUMPDYN" "$c" --help >"$d/help.$c"
done
"$HUMPDYN" help config >"$d/help.config"
# options CMD: the option names `humpdyn CMD --help` gives: those before the help of each
# entry under "Options:" (an entry may name several, --a A --b B), and every name under
# "Common options"
options() {
  awk '/^(Options|Common options)/ { s = 1; c = ($1 == "Common"); next } s && /^$/ { s = 0 }
       s && c { for (i = 1; i <= NF; i++) if ($i ~ /^--/) print $i }
       s && !c && /^  -/ { sub(/^  /, ""); n = split($0, a, "  "); m = split(a[1], w, " ");
                           for (i = 1; i <= m; i++) if (w[i] ~ /^--/) print w[i] }' "$d/help.$1"
}
# the entries of `help config` ("SECTION.KEY text", a wrapped entry joined)
key_entries() {
  awk '/^Config keys:/ { s = 1; next } s && /^  [a-z]/ { if (e != "") print e; e = $0; next }
       s && /^   / { e = e " " $0 } END { if (e != "") print e }' "$d/help.config" |
    sed -E 's/^ +//; s/ +/ /g'
}
# metavar CMD OPTION: after the name on the command's page, else in `help config`
# ("--speed KMH: ..."), else the word after it in the help texts ("--out FILE", "--config FILE")
metavar() {
  local m
  m=$(awk -v o="$2" '/^Options:/ { s = 1; next } s && /^$/ { exit }
        s && /^  -/ { sub(/^  /, ""); n = split($0, a, "  "); m = split(a[1], w, " ");
                      for (i = 1; i < m; i++) if (w[i] == o && w[i + 1] !~ /^--/) { print w[i + 1]; exit } }' "$d/help.$1")
  [ -n "$m" ] || m=$(key_entries | awk -v o="$2" '$2 == o { sub(/:$/, "", $3); print $3; exit }')
  [ -n "$m" ] || m=$(cat "$d/help" "$d/help.config" | grep -oE -- "$2 [A-Z]+" | head -n 1 | awk '{ print $2 }')
  printf '%s\n' "$m"
}
# one_of TEXT: the list of "one of a, b, c (default ...)" or "one of a, b, c" in TEXT
one_of() { sed -nE 's/.*one of ([^()]*[^ (]) \(default.*/\1/p; t; s/.*one of ([^()]*)$/\1/p' <<<"$1" | tr -d ',' | tr ' ' '\n'; }
# the config keys of `help config`, and the entry of one
keys() { key_entries | awk '{ print $1 }'; }
key_line() { key_entries | awk -v k="$1" '$1 == k { print; exit }'; }
# prefix P WORDS...: the words starting with P, sorted
prefix() { local p=$1 w; shift; for w in "$@"; do [[ $w == "$p"* ]] && printf '%s\n' "$w"; done | sort; }

# same DESC GOT-FILE EXPECTED-FILE: equal as sorted lists, and not both empty unless
# EMPTY_OK=1
same() {
  local desc=$1
  sort "$2" >"$2.s"
  sort "$3" >"$3.s"
  if ! cmp -s "$2.s" "$3.s"; then
    fail "$desc" "got:      $(tr '\n' ' ' <"$2.s")" "expected: $(tr '\n' ' ' <"$3.s")"
  elif [ ! -s "$3.s" ] && [ "${EMPTY_OK:-0}" != 1 ]; then
    fail "$desc" "nothing expected: the help parsing found nothing"
  else
    pass "$desc"
  fi
}

# ---- bash ------------------------------------------------------------------------------
# shellcheck disable=SC1090
source "$d/completion.bash"
check "bash: 'complete -F _humpdyn humpdyn' registered" bash -c "source '$d/completion.bash' && complete -p humpdyn | grep -q -- '-F _humpdyn humpdyn'"

# bcomp WORDS...: call the function with COMP_WORDS=(humpdyn WORDS...), the last word the
# one under the cursor; the matches one a line
bcomp() {
  COMP_WORDS=(humpdyn "$@")
  COMP_CWORD=$#
  COMP_LINE="${COMP_WORDS[*]}"
  COMP_POINT=${#COMP_LINE}
  COMPREPLY=()
  _humpdyn
  if [ "${#COMPREPLY[@]}" -gt 0 ]; then printf '%s\n' "${COMPREPLY[@]}"; fi
}
# bcase DESC EXPECTED-LINES WORDS...
bcase() {
  local desc=$1 exp=$2
  shift 2
  bcomp "$@" >"$d/got"
  printf '%s' "$exp" | sed '/^$/d' >"$d/exp"
  same "bash: $desc" "$d/got" "$d/exp"
}

bcase "command names" "$(prefix "" "${commands[@]}" help --help --version)" ""
bcase "help: the commands and config" "$(prefix "" "${commands[@]}" config)" help ""
bcase "help co: config and the commands from 'co'" "$(prefix co "${commands[@]}" config)" help co
EMPTY_OK=1 bcase "help TOPIC: nothing more" "" help info ""
bcase "commands from 'p'" "$(prefix p "${commands[@]}")" p
bcase "commands from 'si'" "$(prefix si "${commands[@]}")" si
for c in "${commands[@]}"; do
  mapfile -t opts < <(options "$c")
  bcase "$c: exactly the options of '$c --help' (${#opts[@]})" "$(prefix -- "${opts[@]}")" "$c" --
done
mapfile -t opts_info < <(options info)
mapfile -t opts_sim < <(options simulate)
EMPTY_OK=1 bcase "info --sa: none (no --samples-per-period)" "$(prefix --sa "${opts_info[@]}")" info --sa
bcase "simulate --sa: --samples-per-period" "$(prefix --sa "${opts_sim[@]}")" simulate --sa
check "bash: info --sa offers nothing" test -z "$(bcomp info --sa)"
check "bash: simulate --sa offers --samples-per-period" test "$(bcomp simulate --sa)" = --samples-per-period

m=$(metavar simulate --method)
mapfile -t methods < <(tr '|' '\n' <<<"$m")
bcase "--method d (metavar $m)" "$(prefix d "${methods[@]}")" simulate --method d
check "bash: --method d offers dopri5 and dop853" test "$(bcomp simulate --method d | sort | tr '\n' ' ')" = "dop853 dopri5 "
bcase "--method=d, split at '='" "$(prefix d "${methods[@]}")" simulate --method = d
bcase "--method=, split at '='" "$(prefix "" "${methods[@]}")" simulate --method =
bcase "--method=d, one word" "$(prefix d "${methods[@]}" | sed 's/^/--method=/')" simulate --method=d

# every option whose metavar lists its values, in the first command that has it
declare -A seen=()
for c in "${commands[@]}"; do
  while read -r o; do
    [ -z "${seen[$o]:-}" ] || continue
    mv=$(metavar "$c" "$o")
    [[ $mv == *'|'* ]] || continue
    seen[$o]=1
    mapfile -t vals < <(tr '|' '\n' <<<"$mv")
    bcase "$c $o: the values of $mv" "$(prefix "" "${vals[@]}")" "$c" "$o" ""
  done < <(options "$c")
done
check "bash: enumerated options found (${#seen[@]})" test "${#seen[@]}" -ge 6

# --param / --param2: the names the help lists
for pc in "bifurcation --param sweep.param" "map --param2 sweep.param2"; do
  set -- $pc
  line=$(key_line "$3")
  mapfile -t names < <(one_of "$line")
  bcase "$1 $2: the $((${#names[@]})) parameter names of its help" "$(prefix "" "${names[@]}")" "$1" "$2" ""
  bcase "$1 $2 h" "$(prefix h "${names[@]}")" "$1" "$2" h
done
EMPTY_OK=1 bcase "--speed: a number, nothing offered" "" simulate --speed ""
EMPTY_OK=1 bcase "unknown command: nothing offered" "" nosuch --

# files after the options whose metavar is FILE (bifurcation has --out --json --plot
# --config --summary)
mkdir -p "$d/files/subdir"
: >"$d/files/alpha.csv"
: >"$d/files/alpha two.ini"
: >"$d/files/beta.json"
nfile=0
while read -r o mv; do
  [ "$mv" = FILE ] || continue
  nfile=$((nfile + 1))
  (cd "$d/files" && bcomp bifurcation "$o" al) >"$d/got"
  printf '%s\n' "alpha two.ini" alpha.csv >"$d/exp"
  same "bash: bifurcation $o al: files" "$d/got" "$d/exp"
done < <(options bifurcation | while read -r o; do echo "$o $(metavar bifurcation "$o")"; done)
check "bash: FILE options of bifurcation found ($nfile)" test "$nfile" -ge 5

# --set SECTION.KEY=VALUE
mapfile -t allkeys < <(keys)
check "help config lists config keys (${#allkeys[@]})" test "${#allkeys[@]}" -ge 30
bcase "--set vehicle.m: keys" "$(prefix vehicle.m "${allkeys[@]}" | sed 's/$/=/')" simulate --set vehicle.m
bcase "--set '': every key" "$(prefix "" "${allkeys[@]}" | sed 's/$/=/')" simulate --set ""
mapfile -t kmethods < <(one_of "$(key_line solver.method)")
bcase "--set solver.method=d, split at '='" "$(prefix d "${kmethods[@]}")" simulate --set solver.method = d
bcase "--set solver.method=, split at '='" "$(prefix "" "${kmethods[@]}")" simulate --set solver.method =
bcase "--set solver.method=d, one word" "$(prefix d "${kmethods[@]}" | sed 's/^/solver.method=/')" simulate --set solver.method=d
EMPTY_OK=1 bcase "--set vehicle.ms=: a number, nothing offered" "" simulate --set vehicle.ms =

# ---- zsh -------------------------------------------------------------------------------
if ! command -v zsh >/dev/null 2>&1; then
  fail "zsh: not installed (apt-get install zsh)"
  finish
fi
mkdir -p "$d/zfunc"
cp "$d/completion.zsh" "$d/zfunc/_humpdyn"
check "zsh -n: the script parses" zsh -n "$d/zfunc/_humpdyn"
rc=0
zsh -f -c "fpath=('$d/zfunc' \$fpath); autoload -Uz compinit; compinit -u -D; print -r -- \$_comps[humpdyn]" \
  >"$d/out" 2>"$d/err" || rc=$?
check "zsh: compinit loads it, exit 0" test "$rc" -eq 0
check "zsh: compinit loads it, nothing on stderr" test ! -s "$d/err"
check "zsh: compinit binds humpdyn to _humpdyn" test "$(cat "$d/out")" = _humpdyn

# The driver: an interactive zsh on a pty; each case types its line and TAB, collects
# the matches compadd is given (printed as HIT:match lines) up to the marker TAB prints
# when completion is done, then clears the line. Output: "CASE:line" then the matches of that line, one a line.
cat >"$d/drive.zsh" <<'EOF'
zmodload zsh/zpty || exit 3
dir=$1; shift
zpty z TERM=dumb zsh -f -i || exit 3
zpty -w z "PS1=''; unset zle_bracketed_paste; fpath=(${(q)dir} \$fpath); autoload -Uz compinit; compinit -u -D"
zpty -w z 'compadd() { if [[ ${@[1,(i)(-|--)]} == *-(O|A|D)\ * ]]; then builtin compadd "$@"; return; fi; local -a __h; builtin compadd -O __h "$@"; (( $#__h )) && print -rl -- "" "HIT:"${^__h}; builtin compadd "$@"; }'
# TAB: complete, then print a marker, so that the next keys are sent only when it is done
zpty -w z 'comp-mark() { zle complete-word; print -rl -- "" "DONE:$((40+2))"; }; zle -N comp-mark'
zpty -w z 'zstyle ":completion:*" insert-tab false; bindkey "^I" comp-mark; print -r -- READY:$((40+2))'
while zpty -r z l; do [[ ${l%%$'\r'*} == READY:42 ]] && break; done
for line in "$@"; do
  print -r -- "CASE:$line"
  zpty -w -n z "$line"$'\t'
  while zpty -r z l; do
    l=${l%%$'\r'*}; l=${l%$'\n'}
    [[ $l == DONE:42 ]] && break
    [[ $l == *HIT:* ]] && print -r -- "${l##*HIT:}"
  done
  zpty -w z $'\C-e\C-u''print -r -- END:$((40+2))'
  while zpty -r z l; do [[ ${l%%$'\r'*} == END:42 ]] && break; done
done
zpty -d z
EOF

zcases=() zexp=()
zcase() { zcases+=("$1"); zexp+=("$2"); }
zcase "humpdyn " "$(prefix "" "${commands[@]}" help)"
zcase "humpdyn help " "$(prefix "" "${commands[@]}" config)"
zcase "humpdyn help c" "$(prefix c "${commands[@]}" config)"
zcase "humpdyn p" "$(prefix p "${commands[@]}")"
zcase "humpdyn h" "$(prefix h "${commands[@]}" help)"
zcase "humpdyn -" "$(prefix - --help --version)"
for c in "${commands[@]}"; do
  mapfile -t opts < <(options "$c")
  zcase "humpdyn $c --" "$(prefix -- "${opts[@]}")"
done
zcase "humpdyn info --sa" ""
zcase "humpdyn simulate --sa" "$(prefix --sa "${opts_sim[@]}")"
zcase "humpdyn simulate --method d" "$(prefix d "${methods[@]}")"
zcase "humpdyn simulate --method=d" "$(prefix d "${methods[@]}")"
mapfile -t names < <(one_of "$(key_line sweep.param)")
zcase "humpdyn bifurcation --param " "$(prefix "" "${names[@]}")"
zcase "humpdyn bifurcation --param=h" "$(prefix h "${names[@]}")"
zcase "humpdyn simulate --set vehicle.m" "$(prefix vehicle.m "${allkeys[@]}")"
zcase "humpdyn simulate --set solver.method=d" "$(prefix d "${kmethods[@]}")"
# _files gives the names quoted as they are to be typed
zcase "humpdyn bifurcation --out $d/files/al" "$(printf '%s\n' 'alpha\ two.ini' alpha.csv)"
zcase "humpdyn bifurcation --summary $d/files/al" "$(printf '%s\n' 'alpha\ two.ini' alpha.csv)"

rc=0
timeout 120 zsh -f "$d/drive.zsh" "$d/zfunc" "${zcases[@]}" >"$d/zout" 2>"$d/zerr" || rc=$?
check "zsh: the zpty driver ran (exit $rc)" test "$rc" -eq 0
[ "$rc" -eq 0 ] || head -5 "$d/zerr"
for i in "${!zcases[@]}"; do
  awk -v c="CASE:${zcases[$i]}" '$0 == c { s = 1; next } /^CASE:/ { s = 0 } s' "$d/zout" |
    sed 's|.*/||' >"$d/got" # _files gives the names without their directory
  printf '%s' "${zexp[$i]}" | sed '/^$/d' >"$d/exp"
  if [ -z "${zexp[$i]}" ]; then
    EMPTY_OK=1 same "zsh: '${zcases[$i]}'" "$d/got" "$d/exp"
  else
    same "zsh: '${zcases[$i]}'" "$d/got" "$d/exp"
  fi
done

finish

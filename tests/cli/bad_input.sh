#!/usr/bin/env bash
# bad_input.sh - every kind of bad input named in docs/cli.md is refused with exit 2,
# exactly one stderr line "humpdyn: error: ..." naming the option, key or value, and no
# output file (neither --out nor --json, nor a temporary) left behind.
source "$(dirname "$0")/lib.bash"

echo "# numeric options: negative, zero, NaN, inf, unparsable, out of range"
numeric=(--speed --height --width --gap --duty --rtol --atol --steps-per-period --record
         --threads)
for opt in "${numeric[@]}"; do
  for v in -1 0 nan NaN inf -inf abc "" 5mm 1e999 0x; do
    expect_error 2 "info $opt '$v'" info "$opt" "$v"
  done
done
for v in -1 nan inf abc 2.5 1e8; do
  expect_error 2 "info --transient '$v'" info --transient "$v"
done
for v in -0.1 1 1.5 nan inf abc; do
  expect_error 2 "info --phase '$v'" info --phase "$v"
done
for v in 0 -3 nan 1e6; do
  expect_error 2 "simulate --samples-per-period '$v'" simulate --samples-per-period "$v"
  expect_error 2 "phase --samples-per-period '$v'" phase --samples-per-period "$v"
done

echo "# the messages name the option, the value and the range"
expect_error_msg 2 "message of --height abc" "^humpdyn: error: --height: 'abc' is not a number$" \
  info --height abc
expect_error_msg 2 "message of --duty 120" "^humpdyn: error: --duty 120: must be in \(0, 100\) percent$" \
  info --duty 120
expect_error_msg 2 "message of --speed nan" "--speed.*nan.*not a finite number" info --speed nan
expect_error_msg 2 "message of --height 300" "--height 300: must be in \(0, 200\] mm" info --height 300
expect_error_msg 2 "message of --rtol 1" "--rtol 1: must be in \[1e-14, 0.01\]" info --rtol 1
expect_error_msg 2 "message of --record 0" "--record 0: must be in \[1, " info --record 0

echo "# every command parses the same way and leaves no --out file"
for cmd in simulate poincare phase psp; do
  expect_error 2 "$cmd --speed -50" "$cmd" --speed -50 --transient 1 --record 1
  expect_error 2 "$cmd --height nan" "$cmd" --height nan --transient 1 --record 1
  expect_error 2 "$cmd --gap inf" "$cmd" --gap inf --transient 1 --record 1
  expect_error 2 "$cmd --duty 0" "$cmd" --duty 0 --transient 1 --record 1
  expect_error 2 "$cmd --duty 100" "$cmd" --duty 100 --transient 1 --record 1
  expect_error 2 "$cmd --method euler" "$cmd" --method euler --transient 1 --record 1
  expect_error 2 "$cmd unknown option" "$cmd" --bogus 1 --transient 1 --record 1
  expect_error 2 "$cmd --set bad syntax" "$cmd" --set vehicle.ms --transient 1 --record 1
done

echo "# enumerations"
for m in euler RK4 dop8 ""; do expect_error 2 "--method '$m'" info --method "$m"; done
expect_error_msg 2 "message of --method" "--method euler: must be one of rk4, dopri5, dop853" \
  info --method euler
for m in fast BATCH ""; do expect_error 2 "--engine '$m'" bifurcation --engine "$m"; done
expect_error_msg 2 "message of --engine" "--engine fast: must be one of auto, batch, scalar" \
  bifurcation --engine fast
for cmd in bifurcation regions map; do
  expect_error_msg 2 "$cmd --engine batch --method dop853" \
    "engine batch runs the fixed-step methods dp8 \\(its default\\) and rk4, not method dop853" \
    "$cmd" --engine batch --method dop853 --transient 1 --record 20
done
for cmd in simulate poincare classify lyapunov; do
  expect_error_msg 2 "$cmd --engine batch" "--engine batch: '$cmd' runs one point on the scalar solver" \
    "$cmd" --engine batch --transient 1 --record 20
done
rc=0
"$HUMPDYN" design --engine batch --method dop853 --out "$CASEDIR/d.csv" 2>"$CASEDIR/d.err" || rc=$?
check "design --engine batch --method dop853: exit 2, one error line, no output" \
  bash -c "[ $rc -eq 2 ] && [ \$(wc -l <'$CASEDIR/d.err') -eq 1 ] && grep -q 'engine batch runs' '$CASEDIR/d.err' && [ ! -e '$CASEDIR/d.csv' ]"
for k in both WIDTH ""; do expect_error 2 "--keep '$k'" info --keep "$k"; done
for x in smooth ""; do expect_error 2 "--xr-rate '$x'" info --xr-rate "$x"; done

echo "# options: unknown, typo, missing value, flag with value, not for this command"
expect_error_msg 2 "unknown option" "unknown option '--frobnicate'" info --frobnicate
expect_error_msg 2 "typo --sped" "did you mean '--speed'" info --sped 40
expect_error_msg 2 "typo --heigth" "did you mean '--height'" simulate --heigth 5
expect_error_msg 2 "typo --trasient=3" "did you mean '--transient'" psp --trasient=3
expect_error_msg 2 "missing value at the end" "--speed: missing value" info --speed
expect_error_msg 2 "missing value before an option" "--height: missing value" info --height --speed 3
expect_error_msg 2 "flag with a value" "--quiet takes no value" info --quiet=yes
expect_error_msg 2 "--plot not for info" "not available for 'info'" info --plot x.png
expect_error_msg 2 "--samples-per-period not for poincare" "not available for 'poincare'" \
  poincare --samples-per-period 10
expect_error_msg 2 "positional argument" "unexpected argument 'extra'" info extra
expect_error_msg 2 "single dash option" "unknown option '-x'" info -x
expect_error_msg 2 "--plot unknown format" "--plot .*unknown format" psp --plot "$TMPROOT/x.gif"

echo "# --set: syntax, unknown section/key, values, vehicle ranges"
for a in vehicle.ms "vehicle=3" ".ms=3" "vehicle.=3" "=3" "" "vehiclems=3"; do
  expect_error_msg 2 "--set '$a'" "expected SECTION.KEY=VALUE" info --set "$a"
done
expect_error_msg 2 "--set unknown section" "unknown section \[car\]" info --set car.ms=300
expect_error_msg 2 "--set unknown key" "unknown key 'mass' in section \[vehicle\]" \
  info --set vehicle.mass=300
expect_error_msg 2 "--set empty value" "--set vehicle.ms=.*'' is not a number" info --set vehicle.ms=
for a in vehicle.ms=0 vehicle.ms=-3 vehicle.mu=0 vehicle.k1=0 vehicle.k1=-1 vehicle.ku=0 \
         vehicle.c1=-1 vehicle.c3=-1 vehicle.c4=-0.5 vehicle.n=0.5 vehicle.n=3.5 vehicle.g=0 \
         vehicle.ms=nan vehicle.k2=inf vehicle.c2=abc vehicle.symmetric_damper=maybe \
         vehicle.tire_liftoff=2 road.height_mm=0 road.width_mm=-1 road.gap_mm=1e6 \
         road.duty_pct=100 road.keep=gap road.xr_rate=none solver.method=euler \
         solver.rtol=0 solver.atol=10 solver.steps_per_period=3 run.speed_kmh=401 \
         run.transient=-1 run.record=0 run.phase=1 run.samples_per_period=0 run.threads=0 \
         run.threads=2000; do
    expect_error 2 "--set $a" info --set "$a"
done
expect_error_msg 2 "message of --set vehicle.ms=-3" "^humpdyn: error: --set vehicle.ms=-3: must be > 0 kg$" \
  info --set vehicle.ms=-3
expect_error_msg 2 "vehicle with 3 static roots" "positive roots" \
  info --set vehicle.k2=1e6 --set vehicle.ms=1

echo "# --config: missing file, syntax, unknown section/key, bad values (with line numbers)"
cfg=$TMPROOT/cfg
mkdir -p "$cfg"
expect_error_msg 2 "missing config file" "--config $cfg/none.ini: cannot open" info --config "$cfg/none.ini"
expect_error_msg 2 "config is a directory" "--config $cfg" info --config "$cfg"
printf '[vehicle]\nms = -3\n' >"$cfg/neg.ini"
expect_error_msg 2 "config negative mass" "^humpdyn: error: .*neg.ini:2: \[vehicle\] ms = -3: must be > 0 kg$" \
  info --config "$cfg/neg.ini"
printf '[vehicle]\nms = 300\nfoo = 1\n' >"$cfg/key.ini"
expect_error_msg 2 "config unknown key" "key.ini:3: unknown key 'foo' in section \[vehicle\]" \
  info --config "$cfg/key.ini"
printf '; comment\n[wheels]\nms = 3\n' >"$cfg/sec.ini"
expect_error_msg 2 "config unknown section" "sec.ini:3: unknown section \[wheels\]" \
  info --config "$cfg/sec.ini"
printf '[road]\nheight_mm = 5\nthis line is wrong\n' >"$cfg/syntax.ini"
expect_error_msg 2 "config syntax error" "syntax.ini:3: syntax error" info --config "$cfg/syntax.ini"
printf '[road\nheight_mm = 5\n' >"$cfg/bracket.ini"
expect_error_msg 2 "config unclosed section" "bracket.ini:1: syntax error" info --config "$cfg/bracket.ini"
printf 'ms = 300\n' >"$cfg/nosec.ini"
expect_error_msg 2 "config key outside a section" "nosec.ini:1: key 'ms' outside any section" \
  info --config "$cfg/nosec.ini"
printf '[run]\nspeed_kmh = nan\n' >"$cfg/nan.ini"
expect_error_msg 2 "config NaN" "nan.ini:2: \[run\] speed_kmh: 'nan' is not a finite number" \
  info --config "$cfg/nan.ini"
printf '[road]\nduty_pct = 120\n' >"$cfg/duty.ini"
expect_error_msg 2 "config duty out of range" "duty.ini:2: \[road\] duty_pct = 120: must be in \(0, 100\) percent" \
  info --config "$cfg/duty.ini"
printf '[solver]\nmethod = euler\n' >"$cfg/method.ini"
expect_error_msg 2 "config bad method" "method.ini:2: \[solver\] method = euler: must be one of" \
  simulate --config "$cfg/method.ini"

echo "# road: conflicting and out-of-range derived inputs"
expect_error_msg 2 "duty conflicts with width and gap" "--duty 40 conflicts with --width 400 and --gap 500" \
  info --duty 40 --width 400 --gap 500
expect_error_msg 2 "derived gap out of range" "--duty 0.1 gives gap_mm = 499500 mm: must be in" \
  info --duty 0.1
printf '[road]\nduty_pct = 40\nwidth_mm = 400\ngap_mm = 500\n' >"$cfg/conflict.ini"
expect_error_msg 2 "config duty conflicts" "\[road\] duty_pct 40 conflicts" info --config "$cfg/conflict.ini"

echo "# one number parser: design's and paper's options and the settings, same verdict, same words"
# err_of ARGS...: the one error line of a refused run (exit 2), without "humpdyn: error: "
err_of() {
  new_case
  local rc=0
  (cd "$CASEDIR" && "$HUMPDYN" "$@" >out 2>err) || rc=$?
  if [ "$rc" -ne 2 ] || [ "$(wc -l <"$CASEDIR/err")" -ne 1 ]; then
    echo "exit $rc: $(head -c 300 "$CASEDIR/err")"
  else
    sed 's/^humpdyn: error: //' "$CASEDIR/err"
  fi
}
# COMMAND OPTION LATER: a command, one of its number options, and a bad option it parses
# after it (an accepted value then gets LATER's message instead)
ints=("design --window-points --top" "paper --points --design-points" "info --threads --height")
dbls=("design --window-from --top" "paper --resolution --design-points" "info --speed --height")
# TEXT|WORDS: the settings' words (docs/cli.md) for a text no number option takes
bad=("abc|is not a number" "|is not a number" "5x|is not a number" " 5x|is not a number"
     "0x|is not a number" "1,5|is not a number" "nan|is not a finite number"
     "-inf|is not a finite number" "1e999|is not a finite number")
for spec in "${ints[@]}" "${dbls[@]}"; do
  read -r cmd opt later <<<"$spec"
  for tw in "${bad[@]}"; do
    t=${tw%%|*} w=${tw#*|}
    got=$(err_of "$cmd" "$opt" "$t")
    check "$cmd $opt '$t': \"$opt: '$t' $w\" (got: $got)" test "$got" = "$opt: '$t' $w"
  done
  # out of every range: the value shown, then the range
  got=$(err_of "$cmd" "$opt" 1e9)
  check "$cmd $opt 1e9: out of range in the settings' words (got: $got)" \
    bash -c '[[ "$1" == "$2 1e9: must be "* ]]' _ "$got" "$opt"
  # accepted by all (blanks around, an exponent): LATER's error comes instead
  for t in " 5" "5 " "1e1"; do
    got=$(err_of "$cmd" "$opt" "$t" "$later" abc)
    check "$cmd $opt '$t' accepted (got: $got)" test "$got" = "$later: 'abc' is not a number"
  done
done
for spec in "${ints[@]}"; do
  read -r cmd opt later <<<"$spec"
  got=$(err_of "$cmd" "$opt" 2.5)
  check "$cmd $opt 2.5: not an integer (got: $got)" test "$got" = "$opt: '2.5' is not an integer"
  got=$(err_of "$cmd" "$opt" 0x10 "$later" abc) # 16, hexadecimal as strtod reads it
  check "$cmd $opt 0x10 accepted as 16 (got: $got)" test "$got" = "$later: 'abc' is not a number"
done
# just outside each bound, with the range each command states for the option
while IFS='|' read -r args want; do
  read -ra a <<<"$args"
  got=$(err_of "${a[@]}")
  check "${a[*]}: '$want' (got: $got)" test "$got" = "$want"
done <<'EOF2'
design --window-points 0|--window-points 0: must be in [1, 1000]
design --window-points 1001|--window-points 1001: must be in [1, 1000]
design --window-from 0.0009|--window-from 0.0009: must be in [0.001, 400]
design --window-from 400.00001|--window-from 400.00001: must be in [0.001, 400]
design --duty-to 99.9991|--duty-to 99.9991: must be in [1e-06, 99.999]
paper --points 1|--points 1: must be in [2, 100000]
paper --points 100001|--points 100001: must be in [2, 100000]
paper --design-points -1|--design-points -1: must be in [0, 50]
paper --resolution 0.00009|--resolution 0.00009: must be in [0.0001, 10]
paper --resolution 10.000001|--resolution 10.000001: must be in [0.0001, 10]
info --threads 0|--threads 0: must be in [1, 1024]
info --threads 1025|--threads 1025: must be in [1, 1024]
EOF2

echo "# commands"
new_case
rc=0
"$HUMPDYN" frobnicate >"$CASEDIR/out" 2>"$CASEDIR/err" || rc=$?
check "unknown command exits 2" test "$rc" -eq 2
check "unknown command message" \
  grep -qx "humpdyn: error: unknown command 'frobnicate' (try 'humpdyn --help')" "$CASEDIR/err"
rc=0
"$HUMPDYN" >"$CASEDIR/out" 2>"$CASEDIR/err" || rc=$?
check "no command exits 2 with one error line" \
  test "$rc" -eq 2 -a "$(wc -l <"$CASEDIR/err")" -eq 1

finish

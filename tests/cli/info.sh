#!/usr/bin/env bash
# info.sh - `humpdyn info`: the derived quantities of docs/physics.md §2-3 (delta_s =
# 0.0800438 m from the corrected eq. 7, delta_u = 0.0164 m, f = V/L, T, phi), the road
# derivation of --duty with --keep width|period, the precedence defaults < config < --set <
# options, the atomic --out file and the --json summary.
source "$(dirname "$0")/lib.bash"

d=$TMPROOT
info() { "$HUMPDYN" info "$@"; }

rc=0
info >"$d/info.csv" 2>"$d/err" || rc=$?
check "info exits 0" test "$rc" -eq 0
check "info: nothing on stderr" test ! -s "$d/err"
check "info: header key,value" test "$(head -n 1 "$d/info.csv")" = "key,value"
check "info: no nan/inf" no_nan "$d/info.csv"
v=$(csv_value "$d/info.csv" delta_s_m)
check "delta_s = 0.0800438 m (docs/physics.md §3.3), got $v" approx "$v" 0.0800438 1e-6
v=$(csv_value "$d/info.csv" delta_u_m)
check "delta_u = 0.0164 m (docs/physics.md §3.3), got $v" approx "$v" 0.016394773 1e-6
v=$(csv_value "$d/info.csv" f_hz)
check "f = V/L = 13.8889 Hz at 50 km/h, L = 1 m, got $v" approx "$v" 13.888888888888889 1e-12
v=$(csv_value "$d/info.csv" T_s)
check "T = 0.072 s, got $v" approx "$v" 0.072 1e-12
check "phi = 0.5" approx "$(csv_value "$d/info.csv" phi)" 0.5 1e-15
check "L = 1 m" approx "$(csv_value "$d/info.csv" L_m)" 1 1e-15
check "H = 0.005 m" approx "$(csv_value "$d/info.csv" H_m)" 0.005 1e-15
check "V = 13.8889 m/s" approx "$(csv_value "$d/info.csv" V_ms)" 13.888888888888889 1e-15
check "derived = duty (none given)" test "$(csv_value "$d/info.csv" derived)" = duty
for k in vehicle.ms vehicle.mu vehicle.k1 vehicle.k2 vehicle.k3 vehicle.ku vehicle.c1 vehicle.c2 \
         vehicle.c3 vehicle.c4 vehicle.n vehicle.g road.height_mm road.width_mm road.gap_mm \
         road.duty_pct road.keep road.xr_rate solver.method solver.rtol solver.atol \
         solver.steps_per_period run.speed_kmh run.transient run.record run.phase run.threads; do
  check "info lists $k" grep -q "^$k," "$d/info.csv"
done
check "paper defaults: ms 315" test "$(csv_value "$d/info.csv" vehicle.ms)" = 315
check "default method dop853" test "$(csv_value "$d/info.csv" solver.method)" = dop853
check "default rtol 1e-10" test "$(csv_value "$d/info.csv" solver.rtol)" = 1e-10

echo "# road derivation (docs/physics.md §2.5)"
road() { info "$@" >"$d/r.csv" && echo "$(csv_value "$d/r.csv" S_m) $(csv_value "$d/r.csv" S0_m) $(csv_value "$d/r.csv" derived)"; }
read -r S G how <<<"$(road --duty 42.4)"
check "--duty 42.4 keeps S = 0.5 m" approx "$S" 0.5 1e-15
check "--duty 42.4: S0 = S/phi - S = 0.679245 m" approx "$G" 0.679245283018868 1e-12
check "--duty 42.4: gap derived" test "$how" = gap
read -r S G how <<<"$(road --duty 42.4 --keep period)"
check "--keep period: S = phi L = 0.424 m" approx "$S" 0.424 1e-12
check "--keep period: S0 = L - S = 0.576 m" approx "$G" 0.576 1e-12
check "--keep period: width+gap derived" test "$how" = width+gap
read -r S G how <<<"$(road --duty 40 --gap 600)"
check "--duty 40 --gap 600: S = 0.4 m (width derived)" test "$how" = width
check "--duty 40 --gap 600: S value" approx "$S" 0.4 1e-12
read -r S G how <<<"$(road --duty 40 --width 400 --gap 600)"
check "consistent --duty --width --gap: nothing derived" test "$how" = none
read -r S G how <<<"$(road --width 300 --gap 700)"
check "--width 300 --gap 700: duty derived" test "$how" = duty
check "--width 300 --gap 700: phi = 0.3" approx "$(csv_value "$d/r.csv" phi)" 0.3 1e-12

echo "# precedence: defaults < config < --set < options"
printf '[vehicle]\nms = 300 ; inline comment\n[road]\nheight_mm = 7\n# comment\n[run]\nspeed_kmh = 60\n' \
  >"$d/a.ini"
info --config "$d/a.ini" >"$d/p.csv"
check "config sets ms" test "$(csv_value "$d/p.csv" vehicle.ms)" = 300
check "config sets height" test "$(csv_value "$d/p.csv" road.height_mm)" = 7
check "config sets speed" test "$(csv_value "$d/p.csv" run.speed_kmh)" = 60
info --config "$d/a.ini" --set road.height_mm=8 >"$d/p.csv"
check "--set beats config" test "$(csv_value "$d/p.csv" road.height_mm)" = 8
info --height 9 --config "$d/a.ini" --set road.height_mm=8 >"$d/p.csv"
check "option beats --set and config, whatever the order" \
  test "$(csv_value "$d/p.csv" road.height_mm)" = 9
info --set vehicle.ms=250 --set vehicle.ms=260 >"$d/p.csv"
check "later --set wins" test "$(csv_value "$d/p.csv" vehicle.ms)" = 260
printf '[road]\ngap_mm = 600\n' >"$d/g.ini"
read -r S G how <<<"$(road --config "$d/g.ini" --duty 40)"
check "--duty overrides a config gap (keep width): S0 = 0.75 m" approx "$G" 0.75 1e-12
printf '[road]\nduty_pct = 40\n' >"$d/h.ini"
read -r S G how <<<"$(road --config "$d/h.ini" --width 500 --gap 600)"
check "--width --gap override a config duty" test "$how" = duty
info --set vehicle.symmetric_damper=yes --set solver.method=rk4 >"$d/p.csv"
check "--set boolean" test "$(csv_value "$d/p.csv" vehicle.symmetric_damper)" = true
check "--set enum" test "$(csv_value "$d/p.csv" solver.method)" = rk4
info --transient 1e3 --speed=70 >"$d/p.csv"
check "integer given as 1e3" test "$(csv_value "$d/p.csv" run.transient)" = 1000
check "--opt=value form" test "$(csv_value "$d/p.csv" run.speed_kmh)" = 70

echo "# --out (atomic) and --json"
rc=0
info --out "$d/o.csv" --json "$d/o.json" >"$d/stdout" || rc=$?
check "info --out --json exits 0" test "$rc" -eq 0
check "--out: nothing on stdout" test ! -s "$d/stdout"
check "--out file written" cmp -s "$d/o.csv" "$d/info.csv"
check "no temporary left" bash -c "! ls '$d' | grep -q '\.tmp\.'"
check "--json is valid JSON" json_ok "$d/o.json"
for k in '"program": "humpdyn"' '"version"' '"command": "info"' '"parameters"' '"vehicle"' \
         '"road"' '"road_si"' '"solver"' '"run"' '"derived"' '"delta_s_m"' '"delta_u_m"' \
         '"f_hz"' '"T_s"' '"phi"' '"L_m"' '"method": "dop853"' '"rtol"' '"transient"' \
         '"results"'; do
  check "--json has $k" grep -qF "$k" "$d/o.json"
done
info --out - >"$d/dash.csv"
check "--out - is stdout" cmp -s "$d/dash.csv" "$d/info.csv"

finish

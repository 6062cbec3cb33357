#!/usr/bin/env bash
# DDS Security tests (label security): credentials from deploy/security/make-credentials.sh, the
# stack secured through deploy/launch.sh --secure, forgers and altered files refused. Each case has
# its own DDS domain (195..197) and waits on processes and topics, never on fixed sleeps.
#   security_test.sh CASE BIN_DIR REPO DOMAIN WORK_DIR
set -uo pipefail
case_name=$1 bin=$2 repo=$3 domain=$4 work=$5
launch="$repo/deploy/launch.sh"
make_creds="$repo/deploy/security/make-credentials.sh"
base="file://$repo/deploy/cyclonedds-loopback.xml"
export CYCLONEDDS_URI="$base"
rm -rf "$work"; mkdir -p "$work"
# shellcheck source=../support/checks.sh
. "$(dirname "${BASH_SOURCE[0]}")/../support/checks.sh"
finish() { checks_summary; exit $?; }
json() {  # file key: prints the value
  /usr/bin/python3 -c "import json,sys; v=json.load(open(sys.argv[1]))[sys.argv[2]]; print('null' if v is None else v)" "$1" "$2"
}
contains() { grep -qF -- "$2" "$1" || { echo "  $1 does not say '$2':"; sed 's/^/    /' "$1" | tail -n 5; return 1; }; }
absent() { [ ! -e "$1" ] || { echo "  $1 exists"; return 1; }; }
status_is() { [ "$1" -eq "$2" ] || { echo "  exit status $1, expected $2"; return 1; }; }

creds="$work/creds"
check "make-credentials.sh makes vehicle 1's credentials" "$make_creds" --vehicle-id 1 --out "$creds"

issue_cert() {  # CA_DIR CN OUT_DIR [STARTDATE ENDDATE]: OUT_DIR/identity{,_key}.pem, CN of vehicle 1, by CA_DIR's identity CA
  local ca=$1 cn=$2 d=$3 dates=(-days 30)
  [ $# -ge 5 ] && dates=(-startdate "$4" -enddate "$5")
  mkdir -p "$d/db" && : > "$d/db/index.txt" && echo 01 > "$d/db/serial"
  printf '[ca]\ndefault_ca=c\n[c]\ndatabase=%s\nnew_certs_dir=%s\nserial=%s\ndefault_md=sha256\npolicy=p\n[p]\norganizationName=supplied\ncommonName=supplied\n' \
    "$d/db/index.txt" "$d/db" "$d/db/serial" > "$d/ca.cnf"
  openssl ecparam -name prime256v1 -genkey -noout -out "$d/identity_key.pem" &&
    openssl req -new -key "$d/identity_key.pem" -subj "/O=AUV vehicle 1/CN=$cn" -out "$d/csr.pem" &&
    openssl ca -batch -config "$d/ca.cnf" -cert "$ca/ca/identity_ca.pem" -keyfile "$ca/ca/identity_ca_key.pem" \
      "${dates[@]}" -in "$d/csr.pem" -out "$d/identity.pem" -notext > "$d/ca.log" 2>&1
}
fragment_from() {  # SRC_IDENTITY_DIR OUT_DIR: OUT_DIR/security.xml, SRC's with OUT_DIR's certificate and key (and permissions, when there)
  local src=$1 d=$2 extra=()
  [ -f "$d/permissions.p7s" ] && extra=(-e "s|file:$src/permissions.p7s|file:$d/permissions.p7s|")
  sed -e "s|file:$src/identity.pem|file:$d/identity.pem|" -e "s|file:$src/identity_key.pem|file:$d/identity_key.pem|" \
    "${extra[@]}" "$src/security.xml" > "$d/security.xml"
}

case "$case_name" in
  forged_commands)
    # Realtime: the plant then applies the newest command of its vehicle whatever its state_seq (a
    # lockstep plant would ignore a forged command for not answering its state, hiding the test).
    # A positive control (the controller's own credentials in a second process) shows the check
    # would see a forged value that got through.
    rogue="$work/rogue"   # a second credential set: its own CAs, which nothing in the stack trusts
    check "an untrusted CA's credential set" "$make_creds" --vehicle-id 1 --out "$rogue"
    check "an expired controller certificate from the stack's own identity CA" \
      issue_cert "$creds" controller "$work/expired" 20200101000000Z 20200201000000Z
    fragment_from "$creds/controller" "$work/expired"
    "$launch" --scenario healthy --mode realtime --duration 30 --csv-topics --out "$work/stack" --domain "$domain" \
      --bin "$bin" --secure "$creds" --quiet > "$work/launch.log" 2>&1 &
    lp=$!
    check "the secured stack publishes state (seen by a secured tap)" \
      "$bin/auv-tap" echo state --count 1 --timeout 30 --domain "$domain" --secure "$creds" > "$work/tap.log" 2>&1
    declare -A uri value expect
    uri[none]=$base;                                         value[none]=142.125;   expect[none]=wrote
    uri[untrusted_ca]="$base,file://$rogue/controller/security.xml"; value[untrusted_ca]=143.125; expect[untrusted_ca]=wrote
    uri[tap_grant]="$base,file://$creds/tap/security.xml";   value[tap_grant]=144.125;  expect[tap_grant]=writer
    uri[expired]="$base,file://$work/expired/security.xml";  value[expired]=145.125;    expect[expired]=participant
    forgers=(none untrusted_ca tap_grant expired)
    declare -A fp
    for f in "${forgers[@]}"; do
      CYCLONEDDS_URI="${uri[$f]}" "$bin/forger" "$domain" 1 "${value[$f]}" 3 > "$work/forger_$f.out" 2> "$work/forger_$f.err" &
      fp[$f]=$!
    done
    for f in "${forgers[@]}"; do wait "${fp[$f]}"; echo "  forger $f: status $? $(cat "$work/forger_$f.out")"; done
    # The positive control: the real controller identity, 2 s, while every packet on lo is captured.
    # Beside it a plain pair (a plain forger and a plain tap, which match each other and nothing of
    # the stack) sends 141.125 in clear: the capture must see that one, and never the control's.
    sniff_ready="$work/sniff.ready"
    /usr/bin/python3 "$(dirname "$0")/sniff_udp.py" lo "$sniff_ready" 141.125 146.125 > "$work/sniff.json" 2>&1 &
    sp=$!
    while [ ! -e "$sniff_ready" ] && kill -0 "$sp" 2>/dev/null; do sleep 0.05; done  # until it captures (an event)
    "$bin/auv-tap" echo command --duration 4 --domain "$domain" > "$work/plain_tap.log" 2>&1 &
    tp=$!
    CYCLONEDDS_URI="$base" "$bin/forger" "$domain" 1 141.125 2 > "$work/forger_plain.out" 2>&1 &
    pp=$!
    CYCLONEDDS_URI="$base,file://$creds/controller/security.xml" "$bin/forger" "$domain" 1 146.125 2 \
      > "$work/forger_control.out" 2> "$work/forger_control.err"
    echo "  control (controller's credentials): $(cat "$work/forger_control.out")"
    wait "$pp" "$tp"
    kill -TERM "$sp" 2>/dev/null; wait "$sp"; sr=$?
    echo "  capture on lo: $(cat "$work/sniff.json")"
    if [ "$sr" -eq 77 ]; then
      echo "SKIP the capture on lo (no CAP_NET_RAW): encryption on the wire not checked"
    else
      clear_count() { /usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['in_clear'][sys.argv[2]])" "$work/sniff.json" "$1"; }
      check "the capture works: the plain pair's 141.125 N crossed lo in clear ($(clear_count 141.125) packets)" \
        test "$(clear_count 141.125)" -gt 0
      check "commands are encrypted: the controller identity's 146.125 N never crossed lo in clear ($(clear_count 146.125) packets)" \
        test "$(clear_count 146.125)" -eq 0
    fi
    wait "$lp"; r=$?
    check "the secured realtime stack ran to its end (launch.sh exit 0)" status_is "$r" 0
    [ "$r" -eq 0 ] || tail -n 5 "$work/launch.log"
    # How far each forger got: what Cyclone refused, per case.
    written() { sed -n 's/^forger: wrote \([0-9]*\) commands.*matched readers max \([0-9]*\)$/\1 \2/p' "$work/forger_$1.out"; }
    for f in none untrusted_ca; do
      read -r n m <<< "$(written "$f")"
      check "forger '$f' wrote (${n:-0} commands) and no reader ever matched it (max ${m:-?})" \
        test "${n:-0}" -gt 1000 -a "${m:-1}" -eq 0
    done
    check "forger 'tap_grant': its ThrusterCommand writer was refused locally (permissions)" \
      contains "$work/forger_tap_grant.out" "forger: writer refused: dds_create_writer: Not Allowed By Security"
    check "forger 'expired': its participant was refused (expired certificate)" \
      contains "$work/forger_expired.out" "forger: participant refused: dds_create_participant: Error: the DDS Security configuration was refused"
    check "Cyclone said why for the expired certificate" contains "$work/forger_expired.err" "expired"
    read -r n m <<< "$(written control)"
    check "the control (controller's credentials) wrote (${n:-0}) and matched the stack (max ${m:-0} readers)" \
      test "${n:-0}" -gt 1000 -a "${m:-0}" -ge 1
    # The recorded applied thrust: ThrusterStatus.commanded is what the plant put on the thrusters.
    check "the run recorded the applied thrust" test -s "$work/stack/topics/thruster_status.csv"
    check "no forged value was ever applied or recorded as a command; the control's was" \
      /usr/bin/python3 - "$work/stack/topics" 141.125 142.125 143.125 144.125 145.125 --control 146.125 <<'EOF'
import csv, sys
folder, args = sys.argv[1], sys.argv[2:]
forged = [float(v) for v in args[:args.index('--control')]]
control = float(args[-1])
def count(file, prefix):
    rows = list(csv.DictReader(open(f"{folder}/{file}")))
    cols = [f"{prefix}{i}" for i in range(1, 9)]
    hits = {v: 0 for v in forged + [control]}
    for r in rows:
        for c in cols:
            x = float(r[c])
            for v in hits:
                if abs(x - v) < 1e-9: hits[v] += 1
    return len(rows), hits
ok = True
for file, prefix, what in (("thruster_status.csv", "commanded", "applied"), ("thruster_command.csv", "u", "commands")):
    n, hits = count(file, prefix)
    print(f"  {file}: {n} samples; {what} values equal to " + ", ".join(f"{v}: {h}" for v, h in hits.items()))
    ok &= all(hits[v] == 0 for v in forged) and hits[control] > 0
sys.exit(0 if ok else 1)
EOF
    check "the plant logged its applied commands" contains "$work/stack/logs/plant.log" "commands applied"
    grep -h "not allowed\|Non secure\|handshake" "$work/stack/logs/plant.log" | sort | uniq -c | head -n 5 | sed 's/^/  plant log: /'
    ;;

  secured_stack)
    # fault1 lockstep secured and plain in the same minutes: the secured run equals offline byte for byte.
    for kind in secured plain; do
      opt=(); [ "$kind" = secured ] && opt=(--secure "$creds")
      t0=$(date +%s.%N)
      check "launch.sh runs fault1 in lockstep $kind" \
        "$launch" --scenario fault1 --mode lockstep --out "$work/lockstep_$kind" --domain "$domain" --bin "$bin" --quiet "${opt[@]}"
      echo "  lockstep $kind: whole launch $(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }') s wall"
    done
    check "every secured process said which identity it is" \
      contains "$work/lockstep_secured/logs/controller.log" "DDS Security: identity 'controller'"
    check "offline auv-sim runs the secured stack's resolved config.yaml" \
      "$bin/auv-sim" run --scenario "$work/lockstep_secured/config.yaml" --out "$work/offline" --quiet
    for f in timeseries.csv metrics.json; do
      check "secured lockstep $f equals offline $f byte for byte" cmp "$work/lockstep_secured/$f" "$work/offline/$f"
    done
    rtf() { sed -n 's/.*lockstep: .* s wall (\([0-9.]*\)× real time).*/\1/p' "$work/lockstep_$1/logs/plant.log" | tail -n 1; }
    rs=$(rtf secured) rp=$(rtf plain)
    echo "  lockstep fault1 real-time factor: secured ${rs:-?}x, plain ${rp:-?}x (same run)"
    check "both lockstep real-time factors are finite numbers" \
      awk -v s="${rs:-x}" -v p="${rp:-x}" 'BEGIN { exit !(s + 0 > 0 && p + 0 > 0) }'
    # The bridge in the plant's place, secured: the mock device, 10 s of the lockstep run replayed
    # as navigation (auv-nav), armed by `auv-bridge arm` (the bridge identity).
    head -n 1002 "$work/lockstep_secured/timeseries.csv" > "$work/nav_10s.csv"
    check "launch.sh --plant bridge --arm runs secured (mock device, 10 s navigation replay)" \
      "$launch" --plant bridge --bridge-config "$repo/bridge/config/mock.yaml" --nav-replay "$work/nav_10s.csv" --arm \
      --scenario healthy --mode realtime --out "$work/bridge" --domain "$domain" --bin "$bin" --quiet --secure "$creds"
    for id in monitor controller bridge nav; do
      check "... $id ran as identity '$id'" contains "$work/bridge/logs/$id.log" "DDS Security: identity '$id'"
    done
    check "... the arm request ran as identity 'bridge' (launch.sh fails a run whose bridge does not confirm arming)" contains "$work/bridge/logs/arm.log" "DDS Security: identity 'bridge'"
    # fault1 realtime secured: the paper's judge (recovery within 15 s).
    check "launch.sh runs fault1 realtime secured for 60 s" \
      "$launch" --scenario fault1 --mode realtime --duration 60 --out "$work/realtime" --domain "$domain" --bin "$bin" \
      --quiet --secure "$creds"
    rec=$(json "$work/realtime/metrics.json" recovery_time_s 2>/dev/null)
    echo "  realtime secured fault1: recovery_time_s ${rec:-?}"
    check "secured realtime fault1 recovers within 15 s" awk -v r="${rec:-null}" 'BEGIN { exit !(r != "null" && r + 0 <= 15) }'
    grep -h "command age at the plant" "$work/realtime/logs/plant.log" | sed 's/^.*\] /  realtime secured plant: /'
    # Round trip, ddsperf ping/pong at 100 Hz, plain and secured (a "perf" identity whose grant
    # allows ddsperf's own topics), in the same minutes.
    perf="$work/perf"
    check "a 'perf' identity for ddsperf" issue_cert "$creds" perf "$perf"
    not_before=$(date -u -d "-1 day" +%Y-%m-%dT%H:%M:%S) not_after=$(date -u -d "+1 day" +%Y-%m-%dT%H:%M:%S)
    cat > "$perf/permissions.xml" <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds><permissions><grant name="perf"><subject_name>CN=perf,O=AUV vehicle 1</subject_name>
<validity><not_before>$not_before</not_before><not_after>$not_after</not_after></validity>
<allow_rule><domains><id>$domain</id></domains>
<publish><topics><topic>DDSPerf*</topic></topics><partitions><partition>*</partition></partitions></publish>
<subscribe><topics><topic>DDSPerf*</topic></topics><partitions><partition>*</partition></partitions></subscribe>
</allow_rule><default>DENY</default></grant></permissions></dds>
EOF
    openssl smime -sign -text -in "$perf/permissions.xml" -out "$perf/permissions.p7s" \
      -signer "$creds/ca/permissions_ca.pem" -inkey "$creds/ca/permissions_ca_key.pem"
    fragment_from "$creds/tap" "$perf"
    for kind in plain secured; do
      u=$base; [ "$kind" = secured ] && u="$base,file://$perf/security.xml"
      CYCLONEDDS_URI=$u ddsperf -i "$domain" -D 30 pong > "$work/pong_$kind.log" 2>&1 &
      pp=$!
      CYCLONEDDS_URI=$u ddsperf -i "$domain" -D 8 -Qminmatch:1 -Qinitwait:10 ping 100Hz > "$work/ping_$kind.log" 2>&1
      echo "  ddsperf ping $kind exit $?"
      kill "$pp" 2>/dev/null; wait "$pp" 2>/dev/null
    done
    # ddsperf's lines: "... mean 21.1us min 12.3us 50% 19.9us 90% ... max ..." per second; the median of their medians.
    rtt() { grep -oE '50% +[0-9.]+us' "$work/ping_$1.log" | awk '{ sub(/us/, "", $2); print $2 }' | sort -n |
            awk '{ a[NR] = $1 } END { if (NR) print a[int((NR + 1) / 2)] }'; }
    tp=$(rtt plain) ts=$(rtt secured)
    echo "  round trip (ddsperf ping 100 Hz / pong, median of per-second medians): plain ${tp:-?} us, secured ${ts:-?} us"
    check "both round trips were measured (finite)" awk -v s="${ts:-x}" -v p="${tp:-x}" 'BEGIN { exit !(s + 0 > 0 && p + 0 > 0) }'
    ;;

  tampered_files)
    check "make-credentials.sh refuses a folder that holds credentials (exit 2)" \
      bash -c '"$1" --vehicle-id 1 --out "$2" 2> "$3"; [ $? -eq 2 ] && grep -q "is not empty" "$3"' _ "$make_creds" "$creds" "$work/again.err"
    cp "$creds/plant/identity.pem" "$work/plant_before.pem"
    check "make-credentials.sh --force replaces them" "$make_creds" --vehicle-id 1 --out "$creds" --force
    check "... with new certificates" bash -c '! cmp -s "$1" "$2"' _ "$work/plant_before.pem" "$creds/plant/identity.pem"
    one_line_exit2() {  # name args...: launch.sh usage error, exit 2 with one line, nothing started
      "$launch" "${@:2}" --scenario fault1 --mode lockstep --out "$work/$1" --bin "$bin" > /dev/null 2> "$work/$1.err"
      local st=$?
      sed 's/^/  /' "$work/$1.err"
      [ "$st" -eq 2 ] && [ "$(wc -l < "$work/$1.err")" -eq 1 ] && [ ! -e "$work/$1/stack.pids" ]
    }
    check "launch.sh --secure on a missing folder: exit 2, one line" one_line_exit2 nodir --secure "$work/nowhere"
    check "launch.sh --secure with domain 231 (Cyclone's access control stops at 230): exit 2, one line" \
      one_line_exit2 dom231 --secure "$creds" --domain 231
    check "check-credentials.sh passes the fresh set" "$repo/deploy/security/check-credentials.sh" "$creds"
    # Least privilege, locally: every identity against every topic's publish side. The table is
    # docs/security.md's (and the README's): who may publish what; everyone else is refused.
    declare -A may=(
      [auv_ThrusterCommand]="controller" [auv_ControllerStatus]="controller"
      [auv_VehicleState]="plant bridge nav" [auv_ThrusterStatus]="plant bridge"
      [auv_FaultCommand]="faults live" [auv_HealthStatus]="monitor" [auv_BridgeRequest]="bridge")
    for t in "${!may[@]}"; do
      for id in controller plant bridge nav faults monitor tap live; do
        CYCLONEDDS_URI="$base,file://$creds/$id/security.xml" "$bin/forger" "$domain" 1 1 0.01 "$t" \
          > "$work/writer_${id}_$t.out" 2>&1
        r=$?
        [[ " ${may[$t]} " == *" $id "* ]] && want=0 || want=11
        check "identity $id: a $t writer is $([ $want -eq 0 ] && echo allowed || echo refused) (forger exit $r)" \
          status_is "$r" "$want"
      done
    done
    run_launch() {  # name: launch.sh on creds, status in $r, stderr in $work/$name.err
      "$launch" --scenario fault1 --mode lockstep --out "$work/$1" --domain "$domain" --bin "$bin" --secure "$creds" \
        > "$work/$1.out" 2> "$work/$1.err"
      r=$?
    }
    started_nothing() { absent "$work/$1/stack.pids" && absent "$work/$1/logs/plant.log"; }
    alter() { cp "$1" "$1.orig" && sed -i "s|$2|$3|" "$1" && ! cmp -s "$1" "$1.orig"; }
    restore() { mv -f "$1.orig" "$1"; }
    direct() {  # name process: the process started by hand on the altered set; status in $r
      timeout 20 "$bin/auv-$2" --scenario fault1 --domain "$domain" --secure "$creds" --mode lockstep > "$work/$1.log" 2>&1
      r=$?
    }
    f="$creds/plant/permissions.p7s"
    check "alter the plant's signed permissions (ThrusterStatus -> ThrusterCommand)" \
      alter "$f" "<topic>auv_ThrusterStatus</topic>" "<topic>auv_ThrusterCommand</topic>"
    run_launch perm
    check "launch.sh refuses it: exit 2" status_is "$r" 2
    check "... naming the file" contains "$work/perm.err" "$f: signature does not verify"
    check "... before any process started" started_nothing perm
    sed 's/^/  /' "$work/perm.err"
    direct perm_plant plant
    check "auv-plant started by hand on it fails" test "$r" -ne 0
    check "... saying the security configuration was refused" contains "$work/perm_plant.log" "the DDS Security configuration was refused"
    check "... with Cyclone's reason (the permissions signature)" contains "$work/perm_plant.log" "validating local permissions"
    grep -h "refused\|PKCS7_verify" "$work/perm_plant.log" | head -n 2 | cut -c1-220 | sed 's/^/  /'
    restore "$f"

    f="$creds/governance.p7s"
    check "alter the signed governance (ENCRYPT -> NONE)" \
      alter "$f" "<data_protection_kind>ENCRYPT" "<data_protection_kind>NONE"
    run_launch gov
    check "launch.sh refuses it: exit 2" status_is "$r" 2
    check "... naming the file" contains "$work/gov.err" "$f: signature does not verify"
    check "... before any process started" started_nothing gov
    sed 's/^/  /' "$work/gov.err"
    direct gov_controller controller
    check "auv-controller started by hand on it fails" test "$r" -ne 0
    check "... saying the security configuration was refused" contains "$work/gov_controller.log" "the DDS Security configuration was refused"
    restore "$f"

    f="$creds/faults/identity_key.pem"
    mv "$f" "$f.orig"
    run_launch missing
    check "a missing key: launch.sh exits 2 naming it" status_is "$r" 2
    check "... naming it" contains "$work/missing.err" "$f: missing"
    check "... before any process started" started_nothing missing
    restore "$f"

    check "an expired certificate for the controller" \
      issue_cert "$creds" controller "$work/expired" 20200101000000Z 20200201000000Z
    f="$creds/controller/identity.pem"
    cp "$f" "$f.orig" && cp "$work/expired/identity.pem" "$f" && cp "$work/expired/identity_key.pem" "$creds/controller/identity_key.pem"
    run_launch expired
    check "an expired certificate: launch.sh exits 2" status_is "$r" 2
    check "... naming it and the reason" contains "$work/expired.err" "$f: does not verify against $creds/ca/identity_ca.pem: certificate has expired"
    check "... before any process started" started_nothing expired
    sed 's/^/  /' "$work/expired.err"
    direct expired_controller controller
    check "auv-controller started by hand with it fails, saying the security configuration was refused" \
      contains "$work/expired_controller.log" "the DDS Security configuration was refused"
    ;;
  *) echo "unknown case $case_name"; exit 2 ;;
esac
finish

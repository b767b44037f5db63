#!/usr/bin/env bash
# Starts lcm-spy so that it decodes every chairlift channel.
#
#   scripts/lcm-spy.sh [--build-only] [--demo] [--screenshot F.png] [lcm-spy options, e.g. --lcm-url=URL]
#
#   --demo            also publish a heartbeat (1 Hz) and joint state of arm a
#                     (50 Hz) from a small Java publisher, to see decoding at once
#   --screenshot F    headless check: under Xvfb, with --demo traffic, open the
#                     joint-state viewer (needs xdotool for the click), save a
#                     screenshot to F and exit. Run inside scripts/netns-run.
#
# Generates the Java bindings of lcmtypes/*.lcm with Debian's lcm-gen, compiles
# them against /usr/share/java/lcm.jar, jars them (build/lcm-spy/chairlift-lcmtypes.jar,
# rebuilt only when a .lcm file changed) and runs lcm.spy.Spy directly: Debian's
# /usr/bin/lcm-spy passes -Xincgc, which JDK 17 rejects. lcm-spy finds the types
# by scanning the class path, so the jar goes on CLASSPATH too.
#
# The URL is --lcm-url if given, else $LCM_DEFAULT_URL, else chairlift's
# udpm://239.255.76.67:7667?ttl=0 (traffic never leaves this host).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${CHAIRLIFT_SPY_BUILD:-$ROOT/build/lcm-spy}"
LCM_JAR=/usr/share/java/lcm.jar
JCHART_JAR=/usr/share/java/jchart2d.jar
JAR="$BUILD/chairlift-lcmtypes.jar"

die() { echo "lcm-spy.sh: $*" >&2; exit 1; }
for tool in lcm-gen javac jar java; do
  command -v "$tool" >/dev/null || die "$tool not found (install liblcm-bin and default-jdk-headless; scripts/setup.sh does)"
done
for j in "$LCM_JAR" "$JCHART_JAR"; do
  [ -f "$j" ] || die "$j not found (install liblcm-java and libjchart2d-java; scripts/setup.sh does)"
done

build_only=0
demo=0
screenshot=""
args=()
url="${LCM_DEFAULT_URL:-udpm://239.255.76.67:7667?ttl=0}"
for a in "$@"; do
  case "$a" in
    --build-only) build_only=1 ;;
    --demo) demo=1 ;;
    --screenshot=*) screenshot="${a#--screenshot=}"; demo=1 ;;
    --screenshot) die "use --screenshot=F.png" ;;
    --lcm-url=*) url="${a#--lcm-url=}" ;;
    *) args+=("$a") ;;
  esac
done
case "$url" in
  udpm://*) [[ "$url" == *ttl=0* ]] || die "LCM URL $url: a udpm URL must say ttl=0 so multicast stays on this host" ;;
esac

shopt -s nullglob
lcm_files=("$ROOT"/lcmtypes/*.lcm)
[ "${#lcm_files[@]}" -gt 0 ] || die "no .lcm files in $ROOT/lcmtypes"

stale=0
[ -f "$JAR" ] || stale=1
for f in "${lcm_files[@]}" "${BASH_SOURCE[0]}"; do [ "$f" -nt "$JAR" ] && stale=1; done
if [ "$stale" = 1 ]; then
  echo "lcm-spy.sh: building $JAR from ${#lcm_files[@]} .lcm files" >&2
  mkdir -p "$(dirname "$BUILD")"
  tmp="$(mktemp -d "$BUILD.tmp.XXXXXX")"
  trap 'rm -rf "$tmp"' EXIT
  lcm-gen --java --jpath "$tmp/src" "${lcm_files[@]}"
  mkdir -p "$tmp/src/chairlift_spy"
  cat > "$tmp/src/chairlift_spy/Demo.java" <<'JAVA'
package chairlift_spy;

/** Publishes a chairlift heartbeat (1 Hz) and joint state (50 Hz) for lcm-spy.sh --demo. */
public class Demo {
    public static void main(String[] args) throws Exception {
        lcm.lcm.LCM bus = new lcm.lcm.LCM(args[0]);
        long seq = 0;
        while (true) {
            long now = System.currentTimeMillis() * 1000;
            chairlift.joint_state_t js = new chairlift.joint_state_t();
            js.utime = now;
            js.arm = "a";
            double t = seq * 0.02;
            for (int k = 0; k < 6; k++) {
                js.position[k] = Math.round(1000 * 0.5 * Math.sin(t + k)) / 1000.0;
                js.velocity[k] = Math.round(1000 * 0.5 * Math.cos(t + k)) / 1000.0;
                js.effort[k] = k * 2.5;
            }
            bus.publish("CHAIRLIFT_JOINT_STATE_A", js);
            if (seq % 50 == 0) {
                chairlift.heartbeat_t hb = new chairlift.heartbeat_t();
                hb.utime = now;
                hb.process = "lcm-spy-demo";
                hb.pid = (int) ProcessHandle.current().pid();
                hb.sequence = seq / 50;
                hb.state = "idle";
                bus.publish("CHAIRLIFT_HEARTBEAT", hb);
            }
            seq++;
            Thread.sleep(20);
        }
    }
}
JAVA
  mapfile -t sources < <(find "$tmp/src" -name '*.java' | sort)
  mkdir -p "$tmp/classes"
  javac -nowarn -encoding UTF-8 -cp "$LCM_JAR" -d "$tmp/classes" "${sources[@]}" 
  [ -n "$(find "$tmp/classes" -name '*.class' -print -quit)" ] || die "javac produced no classes"
  jar cf "$tmp/chairlift-lcmtypes.jar" -C "$tmp/classes" .
  mkdir -p "$BUILD"
  mv -f "$tmp/chairlift-lcmtypes.jar" "$JAR"
  echo "lcm-spy.sh: $(unzip -l "$JAR" | grep -c '\.class$') classes in $JAR" >&2
fi
[ "$build_only" = 1 ] && exit 0

export CLASSPATH="$JAR:$LCM_JAR:$JCHART_JAR${CLASSPATH:+:$CLASSPATH}"
JAVA_OPTS=(-Djava.net.preferIPv4Stack=true -Xmx256m -ea -cp "$CLASSPATH")
demo_pid=""
if [ "$demo" = 1 ]; then
  java "${JAVA_OPTS[@]}" chairlift_spy.Demo "$url" &
  demo_pid=$!
  echo "lcm-spy.sh: demo publisher (pid $demo_pid) on CHAIRLIFT_HEARTBEAT and CHAIRLIFT_JOINT_STATE_A" >&2
fi

if [ -n "$screenshot" ]; then
  [ "${CHAIRLIFT_NETNS:-}" = 1 ] || die "--screenshot publishes: run it inside scripts/netns-run"
  for tool in xvfb-run import; do command -v "$tool" >/dev/null || die "$tool not found (install xvfb and imagemagick)"; done
  out="$(realpath -m "$screenshot")"
  status=0
  URL="$url" OUT="$out" xvfb-run -a -s "-screen 0 1000x500x24" bash -c '
    java "$@" lcm.spy.Spy --lcm-url="$URL" >&2 &
    spy=$!
    sleep 8
    if command -v xdotool >/dev/null; then
      xdotool mousemove 100 43 click --repeat 2 --delay 100 1   # the second row: joint state
      sleep 2
      for w in $(xdotool search --name JOINT_STATE_A); do xdotool windowmove "$w" 330 70; done
    else
      echo "lcm-spy.sh: xdotool not installed; the screenshot shows the channel list only" >&2
    fi
    sleep 2
    import -window root "$OUT.tmp.png"; rc=$?
    kill $spy
    [ "$rc" = 0 ] && mv "$OUT.tmp.png" "$OUT"' bash "${JAVA_OPTS[@]}" || status=$?
  kill "$demo_pid" 2>/dev/null || true
  [ "$status" = 0 ] || die "no screenshot taken (status $status)"
  echo "lcm-spy.sh: screenshot in $out" >&2
  exit 0
fi

echo "lcm-spy.sh: lcm-spy on $url" >&2
if [ -n "$demo_pid" ]; then
  trap 'kill "$demo_pid" 2>/dev/null || true' EXIT
  java "${JAVA_OPTS[@]}" lcm.spy.Spy --lcm-url="$url" "${args[@]}"
else
  exec java "${JAVA_OPTS[@]}" lcm.spy.Spy --lcm-url="$url" "${args[@]}"
fi

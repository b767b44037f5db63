#!/usr/bin/env bash
# Starts lcm-spy so that it decodes every chairlift channel.
#
#   scripts/lcm-spy.sh [--build-only] [lcm-spy options, e.g. --lcm-url=URL]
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
args=()
url="${LCM_DEFAULT_URL:-udpm://239.255.76.67:7667?ttl=0}"
for a in "$@"; do
  case "$a" in
    --build-only) build_only=1 ;;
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
for f in "${lcm_files[@]}"; do [ "$f" -nt "$JAR" ] && stale=1; done
if [ "$stale" = 1 ]; then
  echo "lcm-spy.sh: building $JAR from ${#lcm_files[@]} .lcm files" >&2
  mkdir -p "$(dirname "$BUILD")"
  tmp="$(mktemp -d "$BUILD.tmp.XXXXXX")"
  trap 'rm -rf "$tmp"' EXIT
  lcm-gen --java --jpath "$tmp/src" "${lcm_files[@]}"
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
echo "lcm-spy.sh: lcm-spy on $url" >&2
exec java -Djava.net.preferIPv4Stack=true -Xmx256m -ea -cp "$CLASSPATH" lcm.spy.Spy --lcm-url="$url" "${args[@]}"

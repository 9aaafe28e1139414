#!/usr/bin/env bash
# Installs the SDK from a build tree into a temporary prefix, builds the out-of-tree example plugin
# against it (CMake package and pkg-config), and checks that the *installed* seamtrack lists it,
# passes it through the conformance kit and runs its demo from the installed data.
#   install_and_build_example.sh BUILD_DIR SOURCE_DIR [EXTRA_CXX_FLAGS]
set -euo pipefail
build_dir=$1
source_dir=$2
extra_flags=${3:-}
work=$(mktemp -d /tmp/seamtrack-sdk.XXXXXX)
trap 'rm -rf "$work"' EXIT
prefix=$work/prefix
fail() { echo "FAIL: $*" >&2; exit 1; }

cmake --install "$build_dir" --prefix "$prefix" >/dev/null
for f in include/seamtrack/sdk.hpp include/seamtrack/abi.h include/seamtrack/version.hpp \
         lib/cmake/seamtrack/seamtrackConfig.cmake lib/pkgconfig/seamtrack.pc \
         lib/seamtrack/plugins/simulated-robot.so share/seamtrack/cells/virtual-cell.yaml bin/seamtrack; do
  [ -e "$prefix/$f" ] || fail "not installed: $f"
done
[ ! -e "$prefix/include/seamtrack/host" ] || fail "internal headers were installed"

# 1. CMake: find_package(seamtrack) + seamtrack_add_plugin().
cmake -S "$source_dir/examples/vendor-robot-plugin" -B "$work/example" \
  -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS="$extra_flags" >/dev/null
cmake --build "$work/example" >/dev/null
plugin=$work/example/example-replay-robot.so
[ -f "$plugin" ] || fail "the example did not build"

# 2. pkg-config: the same source compiled by hand.
export PKG_CONFIG_PATH=$prefix/lib/pkgconfig
[ "$(pkg-config --modversion seamtrack)" = "$(sed -n 's/^#define SEAMTRACK_SDK_VERSION "\(.*\)"/\1/p' "$prefix/include/seamtrack/version.hpp")" ] \
  || fail "pkg-config version differs from the SDK header"
mkdir -p "$work/pc"
# shellcheck disable=SC2046
c++ $extra_flags -shared -fPIC -fvisibility=hidden -o "$work/pc/example-replay-robot-pc.so" \
  "$source_dir/examples/vendor-robot-plugin/replay_robot.cpp" $(pkg-config --cflags --libs seamtrack) \
  -Wl,-rpath,"$prefix/lib"

# 3. The installed program lists it (and its own installed plugins, not the build tree's).
"$prefix/bin/seamtrack" plugins --path "$work/example" --json "$work/plugins.json" >/dev/null
python3 - "$work/plugins.json" "$prefix" <<'PY'
import json, sys
j = json.load(open(sys.argv[1])); prefix = sys.argv[2]
names = {p["name"]: p for p in j["plugins"]}
assert "example-replay-robot" in names, names.keys()
assert names["example-replay-robot"]["vendor"] == "Example Vendor"
assert names["simulated-robot"]["file"].startswith(prefix), names["simulated-robot"]["file"]
origins = [d["origin"] for d in j["searched"]]
assert "build tree" not in origins, origins
assert "install" in origins, origins
print("listed:", ", ".join(sorted(names)))
PY

# 4. The conformance kit, with a recorded log from the installed demo's first steps on the
#    installed virtual cell (the whole story is tested in weld_tests); the jobs are installed too.
[ -f "$prefix/share/seamtrack/jobs/weld-pipe.yaml" ] || fail "the example jobs are not installed"
(cd "$work" && "$prefix/bin/seamtrack" demo --manifest "$prefix/share/seamtrack/cells/virtual-cell.yaml" \
  --side 5 --speed 50 --out demo >/dev/null 2>&1) || fail "the installed demo failed"
echo "file: $work/demo/poses.csv" > "$work/params.yaml"
"$prefix/bin/seamtrack" plugins --check "$plugin" --params "$work/params.yaml" >"$work/check.txt" 2>&1 \
  || { cat "$work/check.txt"; fail "the CMake-built example does not conform"; }
"$prefix/bin/seamtrack" plugins --check "$work/pc/example-replay-robot-pc.so" --params "$work/params.yaml" \
  >"$work/check-pc.txt" 2>&1 || { cat "$work/check-pc.txt"; fail "the pkg-config-built example does not conform"; }
grep -q "conforms" "$work/check.txt" || fail "no verdict"
echo "PASS: SDK installed, example built two ways, listed and conformant"

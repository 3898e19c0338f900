#!/usr/bin/env bash
# Applies each of issue 11's five known plant mutations, alone, to a scratch
# worktree of HEAD and lists the tests that fail (docs/testing.md):
#   tests/known_mutations.sh [WORKTREE]      (default: a fresh mktemp dir)
# Every mutation must fail at least one test; the script exits 1 if one
# does not. Not part of ./test.sh: it rebuilds the plant five times.
set -uo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
wt="${1:-$(mktemp -d /tmp/lambda-arm-mutations.XXXXXX)}"
rmdir "$wt" 2>/dev/null || true
git -C "$repo" worktree add -q --detach "$wt" HEAD || exit 1
trap 'git -C "$repo" worktree remove --force "$wt"' EXIT
cd "$wt" || exit 1
export LAMBDA_ARM_VENV="${LAMBDA_ARM_VENV:-$repo/.venv}"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$repo/target/mutations}"
survived=0

# mutate FILE OLD NEW: replaces the one occurrence of OLD in FILE.
mutate() {
    python3 - "$@" <<'EOF' || exit 1
import sys
path, old, new = sys.argv[1:]
text = open(path).read()
if text.count(old) != 1:
    sys.exit(f"{path}: expected exactly one {old!r}; the code moved, update this script")
open(path, "w").write(text.replace(old, new))
EOF
}

run() {
    local name="$1" log
    log="$CARGO_TARGET_DIR/mutation-$name.log"
    mkdir -p "$CARGO_TARGET_DIR"
    printf '== %s\n' "$name"
    {
        cargo test --release --no-fail-fast --test physics_independent \
            --test parameter_mapping --test physics 2>&1
        cargo test --release --no-fail-fast -p experiments --test pinned 2>&1
    } >"$log"
    if grep -qE '^error(\[E[0-9]+\])?: (could not compile|aborting)' "$log"; then
        echo "  did not build (see $log)"
        survived=1
    elif ! grep -qE '^test .* FAILED$' "$log"; then
        echo "  NO TEST FAILED (see $log)"
        survived=1
    else
        grep -E '^test .* FAILED$' "$log" | sed 's/^test /  /; s/ \.\.\. FAILED$//'
    fi
    git checkout -q -- .
}

mutate src/model/params.rs 'reflex_delay: 0.030,' 'reflex_delay: 0.020,'
run reflex_delay_20ms
mutate src/model/muscle.rs '    f3 + f4 * velocity
}' '    f3 - f4 * velocity
}'
run force_velocity_sign
mutate src/variables.rs 'SegmentField::Mass => &mut seg.mass,' 'SegmentField::Mass => &mut seg.inertia,'
run mass_parameter_into_inertia
mutate src/model/arm.rs 'k.velocity[i] = ds * qd[SHOULDER] + de * qd[ELBOW];' \
    'k.velocity[i] = -(ds * qd[SHOULDER] + de * qd[ELBOW]);'
run muscle_velocity_sign
mutate src/model/arm.rs '[-h * qd[1] * (2.0 * qd[0] + qd[1]), h * qd[0] * qd[0]]' \
    '[h * qd[1] * (2.0 * qd[0] + qd[1]), -h * qd[0] * qd[0]]'
run coriolis_sign
exit "$survived"

#!/usr/bin/env bash
# The test command of the README: builds camsim and runs every Rust test in the `ci` profile
# (release optimisation without LTO: quick statistical tests, a short build), then the
# external Mitsuba 3 check (scenes/mitsuba/*.toml through `camsim export-mitsuba`, ~1.5 min on
# 2 cores), the ground-truth format checks and the OpenCV cross-check (scripts/opencv_check.py:
# camsim's filters against cv2's, and `camsim eval` of camsim's detectors against OpenCV's on
# scenes/eval.toml) and the object-detection check (scripts/detection_check.py: HOG against
# scikit-image, the window classifier against scikit-learn, COCO AP against pycocotools, on
# generated train (240) and test (60) sets; ~9 min) in a Python venv that this script creates and fills
# from scripts/requirements.txt on first use.
#
# Environment: CAMSIM_SKIP_PYTHON=1 skips the Python checks (for a machine without Python).
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== the library alone: no clap, indicatif or mimalloc without the default \`cli\` feature"
if cargo tree --no-default-features -e normal --prefix none | grep -E '^(clap|indicatif|mimalloc) '; then
    echo "error: the library without the cli feature depends on the above" >&2
    exit 1
fi
# Type-checked, not compiled: the test build below compiles the same code with the feature on.
cargo check --profile ci --lib --no-default-features

echo "== cargo test (profile ci)"
cargo test --profile ci --all-targets --no-fail-fast
# --all-targets also builds examples/ (checked to compile; run them with `cargo run
# --release --example NAME`) and benches (only run by `cargo bench`). The COCO example is
# run by the detection check below; `cargo test` leaves no target/ci/examples/coco_eval.
cargo build --profile ci --example coco_eval

if [[ "${CAMSIM_SKIP_PYTHON:-0}" == "1" ]]; then
    echo "== Python checks skipped (CAMSIM_SKIP_PYTHON=1)"
    exit 0
fi

echo "== Python venv (.venv)"
PY=${PYTHON:-python3}
if [[ ! -x .venv/bin/python ]]; then
    "$PY" -m venv .venv
fi
stamp=.venv/.requirements.sha
want=$(sha256sum scripts/requirements.txt | cut -d' ' -f1)
if [[ ! -f "$stamp" || "$(cat "$stamp")" != "$want" ]]; then
    .venv/bin/python -m pip install --quiet --upgrade pip
    .venv/bin/python -m pip install --quiet -r scripts/requirements.txt
    echo "$want" > "$stamp"
fi

echo "== Mitsuba 3 cross-check"
.venv/bin/python scripts/mitsuba_check.py --camsim target/ci/camsim

echo "== Ground-truth files through second readers (OpenEXR, pypng, pycocotools)"
.venv/bin/python scripts/truth_check.py --camsim target/ci/camsim

echo "== OpenCV cross-check: filters value by value, detectors' scores side by side"
.venv/bin/python scripts/opencv_check.py --camsim target/ci/camsim

echo "== Object detection: HOG vs scikit-image, windows vs scikit-learn, COCO AP vs pycocotools"
.venv/bin/python scripts/detection_check.py --camsim target/ci/camsim --coco-example target/ci/examples/coco_eval

#!/bin/bash
# Rebuilds the three CMU activity databases with other ingest settings into /tmp/cmdb/NAME (docs/evaluation.md).
#   eval/experiments/build-variant.sh NAME FEATURE_FRAME STRIDE W_POS W_VEL W_ACC [AUGMENTATION]
#   e.g. eval/experiments/build-variant.sh hy-s5 headYaw 5 1 1 1 0.5,1.0,1.5
# then: node .build/eval/tune.js --motiondb /tmp/cmdb/NAME --grid '{"k":[24]}'   (or npm run eval -- --motiondb …)
# An activity's own "augmentation" in ingest/activities.json (basketball: 0.5, 1) wins over AUGMENTATION, and its
# "mirrorWindows" applies as in the shipped build: edit the catalogue to vary those.
set -euo pipefail
cd "$(dirname "$0")/../.."
AUG=${7:-0.5,1.0,1.5}
node scripts/python.mjs -c "
from pathlib import Path
from ingest.cli import build_all, DEFAULT_SOURCE
from ingest.config import BuildConfig
build_all(DEFAULT_SOURCE, Path('/tmp/cmdb/$1'), BuildConfig(feature_frame='$2', stride_frames=$3, group_weights=($4, $5, $6), augmentation=($AUG,)), only=['basketball', 'boxing', 'running'], log=lambda *a: None)
print('built /tmp/cmdb/$1')
"

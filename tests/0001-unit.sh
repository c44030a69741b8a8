#!/bin/sh
# The C unit tests (Check), reported as TAP.
: "${APPFAB_BUILD:=$(cd "$(dirname "$0")/.." && pwd)/build}"
CK_TAP_LOG_FILE_NAME=- CK_FORK=yes exec "$APPFAB_BUILD/tests/unit"

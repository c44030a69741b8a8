# lib.sh: TAP helpers for the numbered shell tests (sourced).
# APPFAB_BIN names the programs under test (plain or sanitizer build).
set -u
: "${APPFAB_BIN:=$(cd "$(dirname "$0")/.." && pwd)/bin}"
TOP=$(cd "$(dirname "$0")/.." && pwd)
PATH=$APPFAB_BIN:$PATH
T=$(mktemp -d "${TMPDIR:-/tmp}/appfab-test.XXXXXX")
trap '[ -n "${KEEP:-}" ] || rm -rf "$T"' EXIT
n=0
nfail=0

ok() {  # ok STATUS DESCRIPTION
	n=$((n + 1))
	if [ "$1" -eq 0 ]; then echo "ok $n - $2"; else echo "not ok $n - $2"; nfail=$((nfail + 1)); fi
}
is() {  # is GOT WANT DESCRIPTION
	if [ "$1" = "$2" ]; then ok 0 "$3"; else ok 1 "$3"; echo "#   got:  '$1'"; echo "#   want: '$2'"; fi
}
like() {  # like GOT EXTENDED-REGEX DESCRIPTION
	if printf '%s' "$1" | grep -Eq -- "$2"; then ok 0 "$3"; else ok 1 "$3"; echo "#   got:  '$1'"; echo "#   want: /$2/"; fi
}
# near GOT WANT TOL DESCRIPTION: |GOT - WANT| <= TOL
near() {
	if awk -v g="$1" -v w="$2" -v t="$3" 'BEGIN { d = g - w; if (d < 0) d = -d; exit !(d <= t) }'; then
		ok 0 "$4"
	else
		ok 1 "$4"; echo "#   got: $1, want: $2 +- $3"
	fi
}
skip() { n=$((n + 1)); echo "ok $n # skip $1"; }
done_testing() { echo "1..$n"; [ "$nfail" -eq 0 ]; }
PY=/usr/bin/python3

#!/bin/sh
# A clone stands alone: nothing tracked reads a path outside the repository, and
# every command the tests, benchmarks, pipelines and CI scripts call comes from a
# package .ci/setup-debian installs or from the base system.
. "$(dirname "$0")/lib.sh"
cd "$TOP"
if [ -d .git ] && command -v git > /dev/null; then
	out=$(git grep -n -I -E '\.\./shared|/work/|\$TOP/\.\.(/|$)|\$top/\.\.(/|$)' -- . ':!tests/0002-standalone.sh' | head -5)
	is "$out" "" "no tracked file refers to a path outside the repository"
else
	skip "not a git checkout"
fi
out=$($PY "$TOP/tests/commands.py" "$TOP")
ok $? "every external command comes from a listed or base package"
echo "$out" | grep -v '	ok$' | sed 's/^/#   /'
like "$(echo "$out" | grep '^groff	')" 'groff-base	ok$' "the man page check's groff is found in groff-base"
like "$(echo "$out" | wc -l)" '^[2-9][0-9]$' "the scan finds a plausible number of commands"
done_testing

#!/usr/bin/python3
"""commands.py TOP: the external commands that appfab's shell tests, benchmarks,
pipelines and CI scripts call, each with the Debian package that provides it.

Prints one line per command (command, path, package, verdict) and exits 1 when a
command is missing or comes from a package that neither .ci/setup-debian lists nor
the base system has (Essential or Priority required, build-essential, git, python3),
directly or as a dependency of one of those. The scan is a tokeniser, not a shell
parser: it reads the word at each command position, after removing quoted awk and
sed programs and comments."""
import glob, os, re, shutil, subprocess, sys

top = sys.argv[1]
scripts = sorted(glob.glob(top + "/tests/*.sh") + glob.glob(top + "/tests/bench/*.sh")
                 + glob.glob(top + "/pipelines/*.sh") + [top + "/.ci/run", top + "/.ci/fetch-data",
                 top + "/examples/inks/make-inks.sh"])

KEYWORDS = set("if then else elif fi do done while until for in case esac ! { } time exec "
               "command return break continue function local export readonly set unset shift "
               "trap wait eval . : true false test [ echo printf read cd pwd kill exit umask "
               "getopts type alias hash ulimit".split())
progs = set(re.search(r"^PROGS = (.*)$", open(top + "/Makefile").read(), re.M).group(1).split())

def dquoted(m):
    """A double-quoted string: only its command substitutions are code."""
    return " ; ".join(re.findall(r"\$\(([^()]*(?:\([^()]*\)[^()]*)*)\)", m.group(0))) or " '' "

def words(text):
    # here-documents hold C, Python or data, not commands
    text = re.sub(r"<<-?\s*['\"]?(\w+)['\"]?[^\n]*\n.*?\n\s*\1\s*\n", "\n", text, flags=re.S)
    text = re.sub(r"\\\n", " ", text)                   # continued lines
    text = re.sub(r"(^|\s)#[^\n]*", " ", text)         # comments
    text = re.sub(r"'[^']*'", " '' ", text)            # awk, sed, Python and literal strings
    text = re.sub(r"\$\{[^}]*\}", "$v", text)       # parameter expansions
    text = re.sub(r"\$\(\([^()]*(?:\([^()]*\)[^()]*)*\)\)", " ", text)  # arithmetic
    text = re.sub(r'"(?:[^"\\]|\\.)*"', dquoted, text)
    text = re.sub(r"(\bin|;;)\s*[\w*|.'-]+\)", ";", text)                # case patterns
    out = []
    for line in text.split("\n"):
        if re.match(r"^\s*[^()\s]*\)\s*$", line) or re.match(r"^\s*[\w*|.-]+\)", line):
            line = re.sub(r"^\s*[^)]*\)", "", line)    # a case pattern
        for seg in re.split(r"\|\||&&|[|;&`(){}]|\$\(|\bthen\b|\bdo\b|\belse\b", line):
            toks = seg.split()
            while toks and (re.match(r"^\w+=", toks[0]) or toks[0] in ("!", "time", "exec", "command", "nice", "env", "timeout")
                            or re.match(r"^-", toks[0]) or re.match(r"^\d+$", toks[0])):
                if toks[0] == "timeout" and len(toks) > 1:
                    toks = toks[1:]
                    while toks and re.match(r"^(-|\d)", toks[0]):
                        toks = toks[1:]
                    continue
                toks = toks[1:]
            if toks:
                out.append(toks[0])
    return out

functions = set()
found = {}
for s in scripts:
    text = open(s).read()
    functions |= set(re.findall(r"^\s*(\w[\w-]*)\s*\(\)", text, re.M))
    for w in words(text):
        found.setdefault(w, s)

# the base system and what the listed packages bring with them
listed = open(top + "/.ci/setup-debian").read()
listed = set(re.search(r'PACKAGES="(.*?)"', listed, re.S).group(1).split())
status = subprocess.run(["dpkg-query", "-W", "-f", "${Package}\t${Essential}\t${Priority}\t${Depends}, ${Pre-Depends}\n"],
                        capture_output=True, text=True).stdout
deps, base = {}, set()
for row in status.splitlines():
    pkg, ess, prio, dep = row.split("\t")
    deps[pkg] = [re.split(r"[\s(:]", alt.strip())[0] for d in dep.split(",") for alt in d.split("|")[:1] if alt.strip()]
    if ess == "yes" or prio == "required":
        base.add(pkg)
roots = listed | base | {"build-essential", "git", "python3"}
closure, todo = set(), list(roots)
while todo:
    p = todo.pop()
    if p in closure:
        continue
    closure.add(p)
    todo.extend(deps.get(p, []))

bad = 0
for w in sorted(found):
    system = re.match(r"^/(usr/)?s?bin/[\w.+-]+$", w)    # called by its full path
    if not system and (w in KEYWORDS or w in functions or w in progs or not re.match(r"^[A-Za-z][\w.+-]*$", w)
                       or w.endswith(".sh") or w.endswith(".py")):
        continue
    path = w if system and os.path.exists(w) else None if system else \
        shutil.which(w, path="/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin")
    if not path:
        print("%s\t-\t-\tnot found (%s)" % (w, os.path.relpath(found[w], top)))
        bad = 1
        continue
    real = os.path.realpath(path)
    pkg = None
    for p in (real, path, "/usr" + real if not real.startswith("/usr") else real[4:]):
        r = subprocess.run(["dpkg-query", "-S", p], capture_output=True, text=True)
        owners = [l for l in r.stdout.splitlines() if not l.startswith("diversion")]
        if r.returncode == 0 and owners:
            pkg = owners[0].split(":")[0].split(",")[0].strip()
            break
    if pkg is None:
        print("%s\t%s\t-\tin no package (%s)" % (w, path, os.path.relpath(found[w], top)))
        bad = 1
    elif pkg in closure:
        print("%s\t%s\t%s\tok" % (w, path, pkg))
    else:
        print("%s\t%s\t%s\tnot in .ci/setup-debian (%s)" % (w, path, pkg, os.path.relpath(found[w], top)))
        bad = 1
sys.exit(bad)

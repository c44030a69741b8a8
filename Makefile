# appfab: one program list, pattern rules, one library (after suckless sbase).
VERSION = 0.1.0
PREFIX = /usr/local
MANPREFIX = $(PREFIX)/share/man
DESTDIR =

PROGS = afs-info afs-dump afs-pack rho-sample env-precompute metric render svbrdf-gen pbr-svbrdf project separate cluster field-plan send-field field-sim magnet-fit lobe-fit route mesh-fibers fibre-warp

# builds use every core (the test run's prove has its own -j); sub-makes share
# the top one's job server
ifeq ($(MAKELEVEL),0)
MAKEFLAGS += -j$(shell nproc 2>/dev/null || echo 2)
endif

BUILD = build
OUT = bin
CC = gcc
CXX = g++
CLANG = clang
WARN = -Wall -Wextra -Wshadow -Wno-unused-parameter
ifeq ($(CI),true)
WARN += -Werror
endif
SAN =
OPT = -O2
# lib/ has one folder per part of the house (formats/stream.md, HACKING.md):
# every folder is on the include path and in the library, by rule.
LIBDIRS = $(sort $(patsubst %/,%,$(dir $(wildcard lib/*/*.c lib/*/*.cc lib/*/*.h))))
CPPFLAGS = -D_GNU_SOURCE -DAPPFAB_VERSION=\"$(VERSION)\" $(LIBDIRS:%=-I%) -I/usr/include/coin -I/usr/include/eigen3 -I/usr/include/lib3mf
# -fno-trapping-math: nothing here traps on floating-point exceptions, and without it
# GCC keeps every comparison-and-select a branch, so loops marked omp simd (the
# colour conversion, the metric) stay scalar
CFLAGS = -std=c11 $(OPT) -g $(WARN) $(SAN) -fopenmp -fno-trapping-math
CXXFLAGS = -std=c++17 $(OPT) -g -Wall -Wextra -Wno-unused-parameter $(SAN) $(CXXPKG) -fopenmp
PKGS = OpenEXR lcms2 openblas ipopt
CXXPKG = $$(pkg-config --cflags OpenEXR)
# --as-needed after the sanitizer flags: GCC links libasan with --no-as-needed, which
# otherwise holds for every library after it (Debian's default is --as-needed), and
# each sanitizer program loaded some 280 libraries, 0.3 s a start
LDFLAGS = $(SAN) -fopenmp -Wl,--as-needed
LDLIBS = $$(pkg-config --libs $(PKGS)) -ltinygltf -l3MF -lcholmod -lgmp -lmpfr -lz -lm -lstdc++
FUZZ_SECONDS = 20

LIBSRC = $(sort $(wildcard lib/*/*.c))
# OpenImageIO's bridge is a shared object of its own, opened on the first image a
# program reads or writes (lib/common/image_oiio_load.c says why)
OIIOSRC = lib/common/image_oiio.cc
LIBCXX = $(filter-out $(OIIOSRC),$(sort $(wildcard lib/*/*.cc)))
LIBHDR = $(sort $(wildcard lib/*/*.h))
# The C++ bridges' objects: the sanitizer build links the plain build's (CGAL's
# templates take minutes to compile and are not what the sanitizers are for)
CXXOBJDIR = $(BUILD)
LIBOBJ = $(LIBSRC:lib/%.c=$(BUILD)/lib/%.o) $(LIBCXX:lib/%.cc=$(CXXOBJDIR)/lib/%.o)
BINS = $(PROGS:%=$(OUT)/%)
OIIOSO = $(CXXOBJDIR)/appfab-oiio.so
SETUP = $(BUILD)/.setup-ok

all: $(BINS) $(OIIOSO)

$(SETUP): .ci/setup-debian
	@mkdir -p $(BUILD)
	sh .ci/setup-debian --check || sh .ci/setup-debian
	@touch $@

$(BUILD)/lib/%.o: lib/%.c $(LIBHDR) | $(SETUP)
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(CFLAGS) -c -o $@ $<

# the C++ bridges (one per C++-only library), compiled once
$(BUILD)/lib/%.o: lib/%.cc $(LIBHDR) | $(SETUP)
	@mkdir -p $(@D)
	$(CXX) $(CPPFLAGS) $(CXXFLAGS) -c -o $@ $<

$(BUILD)/lib/common/image_oiio_load.o: CPPFLAGS += -DAPPFAB_OIIO_BUILT=\"$(CURDIR)/$(OIIOSO)\" \
	-DAPPFAB_OIIO_INSTALLED=\"$(PREFIX)/lib/appfab/appfab-oiio.so\"
$(CXXOBJDIR)/appfab-oiio.so: $(OIIOSRC) lib/common/image_oiio.h lib/common/image_io.h | $(SETUP)
	@mkdir -p $(@D)
	$(CXX) $(CPPFLAGS) $(CXXFLAGS) -fPIC -shared -fvisibility=hidden -o $@ $(OIIOSRC) \
		-Wl,--as-needed $$(pkg-config --libs OpenImageIO)

$(BUILD)/libappfab.a: $(LIBOBJ)
	rm -f $@
	$(AR) rcs $@ $(LIBOBJ)

$(BUILD)/gen/%.usage.h: bin/%.1 lib/stream/man2usage.awk
	@mkdir -p $(@D)
	awk -v prog=$* -f lib/stream/man2usage.awk $< > $@.tmp && mv $@.tmp $@

$(BINS): $(OUT)/%: bin/%.c $(BUILD)/gen/%.usage.h $(BUILD)/libappfab.a | $(OIIOSO)
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(CFLAGS) -include $(BUILD)/gen/$*.usage.h -o $@ $< $(LDFLAGS) $(BUILD)/libappfab.a $(LDLIBS)

# The sanitizer build: the same programs with ASan and UBSan, in build/san/bin, at
# -O2 as the plain build (at -O1 single commands took some 20% longer: tests/0075's
# cluster 1.52 s against 1.30 s).
san: $(SETUP) $(LIBCXX:lib/%.cc=build/lib/%.o) build/appfab-oiio.so
	$(MAKE) BUILD=build/san OUT=build/san/bin OPT=-O2 SETUP=$(SETUP) CXXOBJDIR=build \
		SAN="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined" \
		build/san/bin/afs-info $(PROGS:%=build/san/bin/%) build/san/tests/unit $(TOOLSRC:tests/tools/%.c=build/san/tests/%)

UNITSRC = $(sort $(wildcard tests/unit/*.c))
# Check forks a process per test: OpenImageIO's logging library (log4cplus) hangs
# at exit in a forked child, so the unit tests link only what they use.
UNITLIBS = -Wl,--as-needed $$(pkg-config --libs check lcms2 openblas) -lnlopt -lgmp -lmpfr -lz -lm -lstdc++
$(BUILD)/tests/unit: $(UNITSRC) $(BUILD)/libappfab.a
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(CFLAGS) -o $@ $(UNITSRC) $(LDFLAGS) $(BUILD)/libappfab.a \
		$(UNITLIBS)

# helpers the tests run on the library itself (tests/tools/NAME.c)
TOOLSRC = $(sort $(wildcard tests/tools/*.c))
TOOLS = $(TOOLSRC:tests/tools/%.c=$(BUILD)/tests/%)
$(TOOLS): $(BUILD)/tests/%: tests/tools/%.c $(BUILD)/libappfab.a
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(CFLAGS) -o $@ $< $(LDFLAGS) $(BUILD)/libappfab.a $(LDLIBS)

# make test: unit tests (Check, as TAP) and program tests (numbered shell scripts,
# TAP), run by one prove over two passes: the plain build (tests/NNNN-*.sh) and the
# sanitizer build (build/san/tests/NNNN-*.sh, each a line that runs the same script
# on build/san's programs). The sanitizer pass is for memory and undefined
# behaviour in the programs: it leaves out the tests that check files and docs
# (0002, 0005, and 0006, whose jobs' programs run under the sanitizer in the tests
# of each wing), the install (0030, which links the plain library), the firmware
# (0090: its controller is compiled with cc and avr-gcc, not the sanitizer), the
# walk over the demo meshes (0105: outcomes, of programs 0100 and 0110 run under the
# sanitizer) and the bench scripts' smoke run (0120).
# Most tests are a chain of programs, one at a time, so two jobs left a core idle
# much of the time (the passes one after the other: 1,199 s of tests for 1,592 s of
# CPU on 2 cores); four at once keep both busy. The longest start first, so no job
# idles at the end.
# A program's OpenMP team shares the cores with the other tests: a team's idle
# threads would spin at every barrier and hold a core another test needs (tests/0075's
# cluster tiles: 5 s passive against 9 to 80 s), so they sleep.
SANSKIP = tests/0002-% tests/0005-% tests/0006-% tests/0030-% tests/0090-% tests/0105-% tests/0120-%
ALLTESTS = $(sort $(wildcard tests/[0-9]*.sh))
SANTESTS = $(patsubst tests/%,build/san/tests/%,$(filter-out $(SANSKIP),$(ALLTESTS)))
# the longest first, by their wall time in a make test (both passes side by side)
SLOW = build/san/tests/0110-fibre-print.sh tests/0110-fibre-print.sh build/san/tests/0075-tiles.sh \
	build/san/tests/0100-route.sh build/san/tests/0020-badinput.sh tests/0120-bench.sh \
	build/san/tests/0040-reflectance.sh build/san/tests/0080-magnetic.sh build/san/tests/0072-maps.sh \
	build/san/tests/0050-study.sh tests/0080-magnetic.sh tests/0100-route.sh tests/0020-badinput.sh \
	build/san/tests/0025-outputs.sh tests/0075-tiles.sh tests/0072-maps.sh tests/0040-reflectance.sh tests/0105-meshes.sh
TESTS = $(SLOW) $(filter-out $(SLOW),$(ALLTESTS) $(SANTESTS))
$(SANTESTS): build/san/tests/%: tests/% Makefile
	@mkdir -p $(@D)
	printf '#!/bin/sh\n# %s on the sanitizer build (written by make test)\nAPPFAB_BIN=%s APPFAB_BUILD=%s ASAN_OPTIONS=detect_leaks=0 exec sh %s\n' \
		'$<' '$(CURDIR)/build/san/bin' '$(CURDIR)/build/san' '$(CURDIR)/$<' > $@
test: all $(BUILD)/tests/unit $(TOOLS) san data $(BENCHES) $(SANTESTS)
	OMP_WAIT_POLICY=passive APPFAB_BIN=$(CURDIR)/$(OUT) APPFAB_BUILD=$(CURDIR)/$(BUILD) prove --timer -j4 $(TESTS)

BENCHSRC = $(sort $(wildcard tests/bench/*.c))
BENCHES = $(BENCHSRC:tests/bench/%.c=$(BUILD)/bench/%)
$(BENCHES): $(BUILD)/bench/%: tests/bench/%.c $(BUILD)/libappfab.a
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(CFLAGS) -O3 -o $@ $< $(LDFLAGS) $(BUILD)/libappfab.a -lnlopt $(LDLIBS)

bench: all $(BENCHES)
	@for b in $(BENCHES); do $$b || exit 1; done
	@for b in tests/bench/*.sh; do sh $$b || exit 1; done

# the fuzz target is the stream reader and the helpers under it: lib/stream/ less
# the option parser (which needs a program's generated usage text)
FUZZLIB = $(filter-out lib/stream/args.c,$(wildcard lib/stream/*.c))
fuzz: | $(SETUP)
	@mkdir -p $(BUILD)/fuzz/corpus
	$(CLANG) $(CPPFLAGS) -std=c11 -g -O1 -fsanitize=fuzzer,address,undefined \
		-o $(BUILD)/fuzz/afs_fuzz tests/fuzz/afs_fuzz.c $(FUZZLIB) -lz -lm
	cp tests/fuzz/seeds/* $(BUILD)/fuzz/corpus/
	$(BUILD)/fuzz/afs_fuzz -max_total_time=$(FUZZ_SECONDS) -rss_limit_mb=2048 \
		-max_len=65536 $(BUILD)/fuzz/corpus

# Natural environments (blender-data) and meshes (libcgal-demo), from Debian.
data: data/.fetched
data/.fetched: .ci/fetch-data
	sh .ci/fetch-data data
	@touch $@

demo: all data
	sh pipelines/demo.sh

# pkg-config: everything a program calling any of libappfab's functions links with
PCLIBS = -ltinygltf -l3MF -lcholmod -lgmp -lmpfr -lz -lm -lstdc++ -fopenmp
appfab.pc: Makefile
	@mkdir -p $(BUILD)
	printf 'prefix=%s\nlibdir=$${prefix}/lib\nincludedir=$${prefix}/include\n\nName: appfab\nDescription: computational fabrication of appearance: the appfab stream and its mathematics\nVersion: %s\nLibs: -L$${libdir} -lappfab %s\nRequires: %s\nCflags: -I$${includedir}/appfab -fopenmp\n' \
		'$(PREFIX)' '$(VERSION)' '$(PCLIBS)' '$(PKGS)' > $(BUILD)/appfab.pc

install: all appfab.pc
	mkdir -p $(DESTDIR)$(PREFIX)/bin $(DESTDIR)$(PREFIX)/lib/pkgconfig \
		$(DESTDIR)$(PREFIX)/include/appfab $(DESTDIR)$(MANPREFIX)/man1
	cp -f $(BINS) $(DESTDIR)$(PREFIX)/bin/
	cp -f $(BUILD)/libappfab.a $(DESTDIR)$(PREFIX)/lib/
	mkdir -p $(DESTDIR)$(PREFIX)/lib/appfab
	cp -f $(OIIOSO) $(DESTDIR)$(PREFIX)/lib/appfab/
	cp -f $(LIBHDR) $(DESTDIR)$(PREFIX)/include/appfab/
	cp -f $(BUILD)/appfab.pc $(DESTDIR)$(PREFIX)/lib/pkgconfig/
	for p in $(PROGS); do sed 's/^\.TH \([^ ]*\) 1 appfab/.TH \1 1 "appfab $(VERSION)"/' bin/$$p.1 \
		> $(DESTDIR)$(MANPREFIX)/man1/$$p.1; done

uninstall:
	for p in $(PROGS); do rm -f $(DESTDIR)$(PREFIX)/bin/$$p $(DESTDIR)$(MANPREFIX)/man1/$$p.1; done
	rm -f $(DESTDIR)$(PREFIX)/lib/libappfab.a $(DESTDIR)$(PREFIX)/lib/pkgconfig/appfab.pc
	rm -rf $(DESTDIR)$(PREFIX)/lib/appfab
	rm -rf $(DESTDIR)$(PREFIX)/include/appfab

clean:
	rm -rf $(BUILD) $(BINS)

.PHONY: all san test bench fuzz data demo install uninstall clean appfab.pc

#!/bin/sh
# make install and uninstall under DESTDIR; a print workflow links libappfab through
# pkg-config and writes a frame the programs read.
. "$(dirname "$0")/lib.sh"
d=$T/root
make -s -C "$TOP" install DESTDIR="$d" PREFIX=/usr > "$T/log" 2>&1
ok $? "make install DESTDIR=... PREFIX=/usr"
for p in $(sed -n 's/^PROGS = //p' "$TOP/Makefile"); do
	[ -x "$d/usr/bin/$p" ] && [ -f "$d/usr/share/man/man1/$p.1" ]
	ok $? "$p and its man page are installed"
done
[ -f "$d/usr/lib/libappfab.a" ] && [ -f "$d/usr/include/appfab/afs.h" ]
ok $? "library and headers are installed"
cat > "$T/w.c" <<'C'
#include <afs.h>
int main(void)
{
	struct afs_frame f;
	struct afs_writer w;
	double x[3] = {1, 2.5, 4};
	afs_frame_init(&f, "table", AFS_F64);
	afs_add_axis(&f, "row", 1);
	afs_add_axis(&f, "col", 3);
	afs_writer_init(&w, stdout, "stdout");
	return afs_write_header(&w, &f) || afs_write_f64(&w, x, 3);
}
C
flags=$(PKG_CONFIG_PATH=$d/usr/lib/pkgconfig pkg-config --define-variable=prefix="$d/usr" --cflags --libs appfab)
ok $? "pkg-config knows appfab"
cc -o "$T/w" "$T/w.c" $flags 2> "$T/cc.log"
ok $? "a program links against the installed libappfab"
[ -s "$T/cc.log" ] && sed 's/^/# /' "$T/cc.log"
is "$("$T/w" | afs-dump | tail -1)" "0	1	2.5	4" "and writes a frame afs-dump reads"
make -s -C "$TOP" uninstall DESTDIR="$d" PREFIX=/usr > "$T/log" 2>&1
is "$(find "$d" -type f | wc -l | tr -d ' ')" 0 "make uninstall removes every installed file"
done_testing

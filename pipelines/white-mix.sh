# white-mix.sh, sourced by the pipelines that move targets out of (or into) a
# gamut as thesis Figure 2.11 does: 25% of a matte white mixed into every material.
#   white_mix IN OUT: OUT is IN with each curve of its first frame (rho) made 0.75
#   of itself and 0.25 of the matte white of examples/inks (Lambert, kd 0.80, 0.80,
#   0.78); an svBRDF's weights frame follows unchanged, so each pixel, whose weights
#   sum to 1, is mixed the same way
white_mix() {
	_in=$1 _out=$2
	rho-sample -q --model lambert --kd 0.8,0.8,0.78 -o "$_out.white"
	_info=$(afs-info "$_in")
	_n=$(echo "$_info" | sed -n 's/.*frame 1: rho f64 material=\([0-9]*\) .*/\1/p')
	_lab=$(echo "$_info" | awk '/labels material:/ { sub(/^ *labels material: /, ""); gsub(/ /, ","); print; exit }')
	{ afs-dump "$_out.white"; echo "--"; afs-dump -f 1 "$_in"; } | awk -F '\t' -v OFS='\t' '
		/^--$/ { part = 2; next }
		part != 2 && NR > 1 { w[$2, 0] = $3; w[$2, 1] = $4; w[$2, 2] = $5; next }
		part == 2 && /^material/ { print; next }
		part == 2 { printf "%s\t%s", $1, $2; for (c = 0; c < 3; c++) printf "\t%.17g", 0.75 * $(c + 3) + 0.25 * w[$2, c]; printf "\n" }' |
		afs-pack -k rho -a "material:$_n" -a "theta_h:90:midpoint:0:1.5707963267948966" -a channel ${_lab:+-l "material=$_lab"} -o "$_out.rho"
	_rc=$(echo "$_info" | sed -n 's/.*frame 2: image f32 row=\([0-9]*\) x col=\([0-9]*\) .*/\1 \2/p')
	if [ -n "$_rc" ]; then
		set -- $_rc
		afs-dump -f 2 "$_in" | afs-pack -k image -t f32 -a "row:$1" -a "col:$2" -a channel -m role=weights -o "$_out.w"
		cat "$_out.rho" "$_out.w" > "$_out"
	else
		cat "$_out.rho" > "$_out"
	fi
	rm -f "$_out.white" "$_out.rho" "$_out.w"
}

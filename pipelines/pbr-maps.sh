# pbr-maps.sh, sourced by the pipelines that read PBR maps. pbr-svbrdf --maps finds
# the maps in a folder (by the tags in their names) or a glTF file; the pipelines
# pass on the options that name a map or a material.
#   pbr_role_opt OPT: 0 when OPT names a map or a glTF material (it then takes a value)
#   pbr_maps PATH NAME OPTS...: the absolute --maps PATH and OPTS, checked: what is
#   missing or ambiguous is pbr-svbrdf's one line on standard error, and status 1
pbr_role_opt() {
	case $1 in --base-color | --metallic | --roughness | --glossiness | --diffuse | --specular | --material) return 0 ;; esac
	return 1
}
pbr_maps() {
	_p=$1 _name=$2
	shift 2
	case $_p in /*) ;; *) _p=$PWD/$_p ;; esac
	# the options are passed on as words, so names with blanks cannot be
	for _a in "$_p" "$@"; do
		case $_a in *[[:space:]]*) echo "$_name: $_a: the path holds a blank: rename it" >&2; return 1 ;; esac
	done
	pbr-svbrdf --list-maps --maps "$_p" "$@" > /dev/null || return 1
	echo "--maps $_p $*"
}

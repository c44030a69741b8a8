# pbr-maps.sh, sourced by the pipelines that read a directory of PBR maps:
# pbr_maps DIR NAME prints pbr-svbrdf's map options for DIR, absolute: base-color
# with metallic and roughness, or with glTF's packed metallic-roughness (or orm)
# map, metallic in blue and roughness in green (.png, .tif, .tiff or .exr each).
# A map missing is one line on standard error naming NAME and DIR, and status 1.
pbr_maps() {
	_d=$1
	case $_d in /*) ;; *) _d=$PWD/$_d ;; esac
	_has() { for _e in png tif tiff exr; do [ -f "$_d/$1.$_e" ] && { echo "$_d/$1.$_e"; return 0; }; done; return 1; }
	_need() { _has "$1" || { echo "$2: $_d: no $1.png, .tif, .tiff or .exr$3" >&2; return 1; }; }
	_bc=$(_need base-color "$2") || return 1
	if ! _has metallic > /dev/null && ! _has roughness > /dev/null && _pk=$(_has metallic-roughness || _has orm); then
		echo "--base-color $_bc --metallic $_pk:b --roughness $_pk:g"
		return 0
	fi
	_me=$(_need metallic "$2" " (nor a packed metallic-roughness or orm map)") || return 1
	_ro=$(_need roughness "$2") || return 1
	echo "--base-color $_bc --metallic $_me --roughness $_ro"
}

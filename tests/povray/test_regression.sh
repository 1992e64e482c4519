# SPDX-License-Identifier: GPL-3.0-or-later
# povray-drape without a drape block renders POV-Ray's own sample scenes
# (Debian's povray-examples) to the same pixels as Debian's povray, built
# from the same source package without Drape's patches.  One render
# thread: POV-Ray 3.7's jittered area lights and radiosity differ between
# two multi-threaded runs of the same binary.
set -eu
. "${srcdir:-.}/tests/tap.sh"
. "$srcdir/tests/povray/lib.sh"
skip_without_povray
scenes=/usr/share/povray-3.7/scenes
include=/usr/share/povray-3.7/include
if [ ! -x /usr/bin/povray ] || [ ! -d "$scenes" ]; then
	echo "1..0 # SKIP needs Debian's povray and povray-examples (scripts/setup)"
	exit 0
fi

render() { # BINARY SCENE OUT
	(cd "$(dirname "$2")" && "$1" "+I$(basename "$2")" "+L$include" \
		+W80 +H60 +WT1 -D -P +FN "+O$3" -GA)
}

# photons: phot_met_glass, optics, glassthing; radiosity: cornell; area
# lights (jittered and circular), spot lights, media, patterns, CSG
for s in advanced/chess2.pov textures/patterns/agate.pov \
	lights/spotlite.pov lights/arealit1.pov lights/shadows.pov \
	lights/circular.pov radiosity/cornell.pov lights/phot_met_glass.pov \
	advanced/optics.pov lights/glassthing.pov advanced/woodbox.pov \
	advanced/wineglass.pov advanced/biscuit.pov; do
	b=$(echo "$s" | tr / _)
	same_as_debian() {
		render /usr/bin/povray "$scenes/$s" "$tmp/$b.debian.png" >"$tmp/$b.debian.log" 2>&1 ||
			{ tail -n 5 "$tmp/$b.debian.log"; return 1; }
		render "$POVRAY_DRAPE" "$scenes/$s" "$tmp/$b.drape.png" >"$tmp/$b.drape.log" 2>&1 ||
			{ tail -n 5 "$tmp/$b.drape.log"; return 1; }
		same_pixels "$tmp/$b.debian.png" "$tmp/$b.drape.png"
	}
	check "$s: the same pixels as Debian's povray" same_as_debian
done

done_testing

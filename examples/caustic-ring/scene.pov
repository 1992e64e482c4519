// SPDX-License-Identifier: GPL-3.0-or-later
// caustic-ring (paper Fig. 7): a polished metal ring on a floor focuses a
// low light into a bright curve inside it (photons).  The edit sketches a
// curve on the caustic and a target curve beside it; the caustic follows,
// while the ring, the light and the direct shadows stay as they are.
//
//   scripts/example caustic-ring        (before.png, after.png in out/)
#version 3.7;
#ifndef (Drape)   #declare Drape = 1;   #end // 0: the unedited render
#ifndef (Photons) #declare Photons = 1; #end // 0: no photons (tests)

global_settings {
  assumed_gamma 1.0
  #if (Photons) photons { spacing 0.008 autostop 0 } #end
}
background { color rgb <0.2, 0.22, 0.26> }

camera {
  location <0, 3.6, -2.6>
  look_at  <0, 0, 0.2>
  angle 48
}
light_source { <-6, 2.2, -1> color rgb 1.3 }

#include "floor.inc"

object {
  floor_mesh
  pigment { color rgb <0.55, 0.5, 0.45> }
  finish { ambient 0.05 diffuse 0.7 }
}
difference {
  cylinder { <0, 0, 0>, <0, 0.4, 0>, 1 }
  cylinder { <0, -0.01, 0>, <0, 0.41, 0>, 0.96 }
  pigment { color rgb <0.9, 0.85, 0.7> }
  finish { ambient 0 diffuse 0.05 reflection { 0.95 metallic } specular 0.6 roughness 0.01 }
  photons { target reflection on refraction off }
}

// the sketch: a curve along the caustic through its cusp (Source), and
// the curve it goes to, through Target
#declare Source = <0.45, 0, 0>;
#declare Target = <0, 0, 0>;

#if (Drape)
  drape {
    bake "caustic-ring.vdb"
    caustic
    sketch { from <0.25, 0, -0.35>, Source, <0.25, 0, 0.35>
             to   <-0.1, 0, -0.45>, Target, <-0.1, 0, 0.45>
             samples 12 }
    region { <0.2, 0, 0>, 2 }
  }
#end

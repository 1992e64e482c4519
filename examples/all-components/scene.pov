// SPDX-License-Identifier: GPL-3.0-or-later
// all-components (paper Fig. 1): four edits at once on one floor, each of
// its own component with its own drag.  A red ball's shadow slides right
// and its reflection slides left; a glass ball's caustic (photons) is
// pulled forward; the checker of the floor (a solid texture) is shifted
// along the floor.  Lights, balls and camera stay where they are.
//
//   scripts/example all-components      (before.png, after.png in out/)
#version 3.7;
#ifndef (Drape)      #declare Drape = 1;      #end // 0: the unedited render
#ifndef (Plain)      #declare Plain = 0;      #end // 1: no shadows, mirror or photons (tests)
#ifndef (Shadows)    #declare Shadows = !Plain; #end // 0: no shadows (tests)
#ifndef (Mirror)     #declare Mirror = !Plain;  #end // 0: a matte floor (tests)
#ifndef (Photons)    #declare Photons = !Plain; #end // 0: no photons (tests)
#ifndef (Shadow)     #declare Shadow = 1;     #end // 0: leave that edit out (tests)
#ifndef (Reflection) #declare Reflection = 1; #end
#ifndef (Caustic)    #declare Caustic = 1;    #end
#ifndef (Texture)    #declare Texture = 1;    #end

global_settings {
  assumed_gamma 1.0
  #if (Photons) photons { spacing 0.01 autostop 0 } #end
}
background { color rgb <0.3, 0.35, 0.45> }

camera {
  location <0, 3.0, -3.6>
  look_at  <0, 0.2, 1.0>
  angle 52
}
light_source {
  <-2, 6, 4> color rgb 1.1
  #if (!Shadows) shadowless #end
}

#include "floor.inc"

object {
  floor_mesh
  pigment {
    checker color rgb <0.7, 0.68, 0.62> color rgb <0.35, 0.34, 0.32>
    scale 0.5 translate <0.01, 0.01, 0.01>
  }
  finish { ambient 0.1 diffuse 0.7 #if (Mirror) reflection 0.3 #end }
}
sphere {
  <-0.9, 0.45, 1.2>, 0.45
  pigment { color rgb <0.85, 0.12, 0.08> }
  finish { ambient 0.15 diffuse 0.8 }
}
sphere {
  <1.0, 0.45, 1.0>, 0.45
  pigment { color rgbf <1, 1, 1, 0.95> }
  finish { ambient 0 diffuse 0 reflection 0.05 specular 0.6 roughness 0.005 }
  interior { ior 1.5 }
  photons { target refraction on reflection off }
}

#if (Drape)
  #if (Shadow)
    // the red ball's shadow, in front of it, slides right
    drape { bake "all-components.vdb" shadow
            drag <-0.55, 0, 0.55>, <0.0, 0, 0.2>  region { <-0.55, 0, 0.55>, 1.8 } }
  #end
  #if (Reflection)
    // the red ball's reflection slides left
    drape { bake "all-components.vdb" reflection
            drag <-0.7, 0, 0.1>, <-1.5, 0, -0.2>  region { <-0.7, 0, 0.1>, 2.2 } }
  #end
  #if (Caustic)
    // the glass ball's caustic, behind it, is pulled forward
    drape { bake "all-components.vdb" caustic
            drag <1.2, 0, 0.75>, <1.45, 0, -0.1>  region { <1.2, 0, 0.75>, 2.2 } }
  #end
  #if (Texture)
    // the checker slides along the floor at the back
    drape { bake "all-components.vdb" texture
            drag <0, 0, 2.5>, <0.25, 0, 2.5>  region { <0, 0, 2.5>, 1.5 } }
  #end
#end

// SPDX-License-Identifier: GPL-3.0-or-later
// texture-rock (paper Fig. 5): a solid (3D) texture slid over a rock
// without the pattern changing.  Side by side with what a plain space
// deformation does: translating the texture by the same drag vector moves
// it through the rock, so the cells change shape where the surface bends.
//
//   scripts/example texture-rock     (before, after and space .png)
#version 3.7;
#ifndef (Drape) #declare Drape = 1; #end  // 0: the unedited texture
#ifndef (Space) #declare Space = 0; #end  // 1: the space deformation
#ifndef (Flat)  #declare Flat = 0;  #end  // 1: pigment only (tests)

global_settings { assumed_gamma 1.0 }
background { color rgb <0.55, 0.6, 0.7> }

camera {
  location <0.4, 0.9, -4.2>
  look_at  <0.1, 0, 0>
  angle 46
}
light_source { <-4, 6, -6> color rgb 1.1 }

// the drag: a point at the front of the rock to one 0.57 radians round it
#declare Source = <0, 0, -1.2105>;
#declare Target = <0.5711, 0, -0.8910>;

#include "rock.inc"

object {
  rock_mesh
  pigment {
    checker color rgb <0.85, 0.75, 0.55> color rgb <0.35, 0.3, 0.28>
    scale 0.3 translate <0.14, 0.15, 0.14>
    #if (Space) translate Target - Source #end
  }
  #if (Flat)
    finish { ambient 1 diffuse 0 }
  #else
    finish { ambient 0.15 diffuse 0.8 }
  #end
}

#if (Drape & !Space)
  drape {
    bake "texture-rock.vdb"
    texture
    drag Source, Target
    region { Source, 2 }  // room for the drag: the map at Target answers Source
  }
#end

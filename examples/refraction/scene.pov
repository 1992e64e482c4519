// SPDX-License-Identifier: GPL-3.0-or-later
// refraction: a yellow ball behind a slab of glass, in front of a checker
// wall.  The edit moves what is seen through the slab: the ball's image
// slides up and right over the glass, while the ball, the glass and the
// camera stay where they are.
//
//   scripts/example refraction          (before.png, after.png in out/)
#version 3.7;
#ifndef (Drape) #declare Drape = 1; #end // 0: the unedited render
#ifndef (Glass) #declare Glass = 1; #end // 0: an opaque slab (tests)

global_settings { assumed_gamma 1.0 max_trace_level 8 }
background { color rgb <0.3, 0.35, 0.45> }

camera {
  location <0, 1.0, -3>
  look_at  <0, 0.7, 1>
  angle 50
}
light_source { <-3, 6, -5> color rgb 1.0 }

plane { y, 0 pigment { color rgb <0.5, 0.45, 0.4> } finish { ambient 0.15 diffuse 0.7 } }
plane {
  z, 3
  pigment { checker color rgb <0.8, 0.8, 0.75> color rgb <0.25, 0.3, 0.35> scale 0.4 }
  finish { ambient 0.2 diffuse 0.7 }
}
sphere {
  <-0.4, 0.6, 2.0>, 0.35
  pigment { color rgb <0.95, 0.8, 0.1> }
  finish { ambient 0.2 diffuse 0.8 }
}

// the slab: its front face is front.obj (baked), its back 0.2 behind
box {
  <-1.2, 0, 0.8>, <1.2, 1.6, 1.0>
  #if (Glass)
    pigment { color rgbf <0.97, 0.99, 1, 0.95> }
    finish { ambient 0 diffuse 0.05 reflection 0.05 }
    interior { ior 1.5 }
  #else
    pigment { color rgb <0.6, 0.7, 0.75> }
    finish { ambient 0.15 diffuse 0.7 }
  #end
}

// where the camera sees the ball through the front face, and where the
// edit moves that image to
#declare Source = <-0.30, 0.70, 0.8>;
#declare Target = <0.45, 0.90, 0.8>;

#if (Drape)
  drape {
    bake "refraction.vdb"
    refraction
    drag Source, Target
    region { Source, 2 }
  }
#end

// SPDX-License-Identifier: GPL-3.0-or-later
// reflection (paper Fig. 1c): a red ball and a blue box stand on a dark
// mirror floor.  The edit slides the ball's reflection over the floor to
// the right, without moving the ball, the camera or the floor.
//
//   scripts/example reflection          (before.png, after.png in out/)
#version 3.7;
#ifndef (Drape)  #declare Drape = 1;  #end // 0: the unedited render
#ifndef (Mirror) #declare Mirror = 1; #end // 0: a matte floor (tests)

global_settings { assumed_gamma 1.0 }
background { color rgb <0.3, 0.35, 0.45> }

camera {
  location <0, 2.4, -3.2>
  look_at  <0, 0.3, 1.2>
  angle 50
}
light_source { <-3, 6, -4> color rgb 1.0 }

#include "floor.inc"

object {
  floor_mesh
  pigment { color rgb <0.12, 0.12, 0.14> }
  finish { ambient 0.1 diffuse 0.5 #if (Mirror) reflection 0.8 #end }
}
sphere {
  <-0.7, 0.45, 1.6>, 0.45
  pigment { color rgb <0.85, 0.12, 0.08> }
  finish { ambient 0.15 diffuse 0.8 }
}
box {
  <0.5, 0, 2.2>, <1.3, 0.8, 3.0>
  pigment { color rgb <0.15, 0.3, 0.8> }
  finish { ambient 0.15 diffuse 0.8 }
}

// where the camera sees the ball's reflection on the floor, and where the
// edit moves it to
#declare Source = <-0.59, 0, 0.84>;
#declare Target = <0.35, 0, 0.55>;

#if (Drape)
  drape {
    bake "reflection.vdb"
    reflection
    drag Source, Target
    region { Source, 2 }
  }
#end

// SPDX-License-Identifier: GPL-3.0-or-later
// two-lights: a box lit by two lights casts two shadows on the floor; the
// edit moves only light 1's shadow.  Light 2's shadow stays where it is.
//
//   scripts/example two-lights
#version 3.7;
#ifndef (Drape)  #declare Drape = 1;  #end  // 0: the unedited render
#ifndef (Light1) #declare Light1 = 1; #end  // 0: light 1 dark (tests)

global_settings { assumed_gamma 1.0 }
background { color rgb <0.6, 0.7, 0.9> }

camera {
  location <0, 5.2, -4.2>
  look_at  <0, 0.3, 1.0>
  angle 56
}

// light 1 from the front left, light 2 from the front right: the shadows
// fall to the back right and the back left of the box
light_source { <-3, 5, -1.5> color rgb 0.65 * Light1 }
light_source { < 3, 5, -1.5> color rgb 0.65 }

#include "room.inc"
#include "box.inc"

object {
  room_mesh
  pigment { color rgb <0.85, 0.85, 0.8> }
  finish { ambient 0.12 diffuse 0.85 }
}
object {
  box_mesh
  pigment { color rgb <0.3, 0.45, 0.75> }
  finish { ambient 0.12 diffuse 0.85 }
}

#if (Drape)
  #include "edits.drape"
#end

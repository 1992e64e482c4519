// SPDX-License-Identifier: GPL-3.0-or-later
// keyframed: a drag that follows clock.  Each frame re-parses the scene
// and re-solves the edit: the box's shadow swings round on the floor as
// the clock runs from 0 (no drag: the unedited image) to 1.
//
//   scripts/example keyframed        (frame0.png .. frame4.png)
#version 3.7;
#ifndef (Drape)   #declare Drape = 1;   #end
#ifndef (Shadows) #declare Shadows = 1; #end // 0: no shadows (tests)

global_settings { assumed_gamma 1.0 }
background { color rgb <0.6, 0.7, 0.9> }

camera {
  location <0, 5.2, -4.2>
  look_at  <0, 0.3, 1.0>
  angle 56
}
light_source { <-2.5, 5, -1.5> color rgb 1.1 #if (!Shadows) shadowless #end }

#include "room.inc"
#include "box.inc"

object {
  room_mesh
  pigment { color rgb <0.85, 0.85, 0.8> }
  finish { ambient 0.12 diffuse 0.85 }
}
object {
  box_mesh
  pigment { color rgb <0.35, 0.6, 0.35> }
  finish { ambient 0.12 diffuse 0.85 }
}

// a point near the shadow's far corner, swung 45 degrees round the box's
// front corner: out of the shadow, onto the lit floor beside it
#macro Swing(P, Pivot, Degrees)
  (Pivot + vrotate(P - Pivot, <0, -Degrees, 0>))
#end
#declare Grab = <1.1, 0, 1.3>;

#if (Drape)
  drape {
    bake "keyframed.vdb"
    shadow light 1
    drag Grab, Swing(Grab, <0.5, 0, 0>, -45 * clock)
    pin <0.5, 0, 0>
    region { <0.8, 0, 1.2>, 2 }
  }
#end

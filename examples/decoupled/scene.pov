// SPDX-License-Identifier: GPL-3.0-or-later
// decoupled: two drape blocks, two components.  The box's shadow is
// dragged to the left while the floor's solid texture is dragged to the
// right: each component follows its own edit.
//
//   scripts/example decoupled
#version 3.7;
#ifndef (Drape)       #declare Drape = 1;       #end // 0: unedited
#ifndef (ShadowEdit)  #declare ShadowEdit = 1;  #end // the shadow block
#ifndef (TextureEdit) #declare TextureEdit = 1; #end // the texture block
#ifndef (Shadows)     #declare Shadows = 1;     #end // 0: no shadows (tests)
#ifndef (Tex)         #declare Tex = 1;         #end // 0: plain floor (tests)

global_settings { assumed_gamma 1.0 }
background { color rgb <0.6, 0.7, 0.9> }

camera {
  location <0, 5.2, -4.2>
  look_at  <0, 0.3, 1.0>
  angle 56
}

light_source {
  <2.5, 5, -1.5> color rgb 1.1
  #if (!Shadows) shadowless #end
}

#include "room.inc"
#include "box.inc"

object {
  room_mesh
  #if (Tex)
    pigment { checker color rgb <0.9, 0.88, 0.8> color rgb <0.55, 0.6, 0.7> scale 0.5 }
  #else
    pigment { color rgb <0.85, 0.85, 0.8> }
  #end
  finish { ambient 0.12 diffuse 0.85 }
}
object {
  box_mesh
  pigment { color rgb <0.75, 0.25, 0.15> }
  finish { ambient 0.12 diffuse 0.85 }
}

#if (Drape)
  #include "edits.drape"
#end

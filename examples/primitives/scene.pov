// SPDX-License-Identifier: GPL-3.0-or-later
// primitives: a block and a ball on a floor plane; the edit drags the
// block's shadow across the floor towards the viewer, without moving the
// light or the block.  A plain POV-Ray scene of primitives, and its drape
// block names no bake: povray-drape bakes the scene's own surfaces at the
// first render and keeps that bake in drape-cache/ beside the scene (only
// the floor: DRAPE_BAKE_OPTIONS="only=Floor", as bake.opts says).
//
//   scripts/example primitives           (before.png, after.png in out/)
//   povray-drape +Iscene.pov +W640 +H480 Declare=Drape=1
#version 3.7;
#ifndef (Drape)   #declare Drape = 1;   #end // 0: the unedited render
#ifndef (Shadows) #declare Shadows = 1; #end // 0: no shadows (tests)

global_settings { assumed_gamma 1.0 }
background { color rgb <0.6, 0.7, 0.9> }

camera {
  location <0, 3, -6>
  look_at  <0.2, 0.5, 0.4>
  angle 45
}

// low on the left: the block's shadow reaches along the floor, rightwards
light_source {
  <-6, 6, -2> color rgb 1.1
  #if (!Shadows) shadowless #end
}

#declare Floor = plane { y, 0 }
#declare Ball = sphere { <1.3, 0.7, 0.6>, 0.7 }

object { Floor pigment { color rgb <0.85, 0.85, 0.8> } finish { ambient 0.12 diffuse 0.85 } }
object { Ball pigment { color rgb <0.35, 0.55, 0.85> } finish { ambient 0.12 diffuse 0.85 } }
box {
  <-1.6, 0, -0.3>, <-1.0, 0.9, 0.3>
  pigment { color rgb <0.75, 0.25, 0.15> }
  finish { ambient 0.12 diffuse 0.85 }
}

#if (Drape)
  #include "edits.drape"
#end

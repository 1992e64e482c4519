// SPDX-License-Identifier: GPL-3.0-or-later
// shadow-wall (paper Fig. 3): a box on a floor in front of a wall; its
// shadow falls on the floor behind it.  The edit drags that shadow up onto
// the wall without moving the light or the box.
//
//   scripts/example shadow-wall          (before.png, after.png in out/)
//
// Render it yourself after `drape mesh2pov` wrote room.inc and box.inc and
// `drape bake` wrote shadow-wall.vdb into the working folder:
//   povray-drape +Iscene.pov +W640 +H480 Declare=Drape=1
#version 3.7;
#ifndef (Drape)   #declare Drape = 1;   #end // 0: the unedited render
#ifndef (Shadows) #declare Shadows = 1; #end // 0: no shadows (tests)
#ifndef (Area)    #declare Area = 1;    #end // 0: a point light (bench/render)

global_settings { assumed_gamma 1.0 }
background { color rgb <0.6, 0.7, 0.9> }

camera {
  location <2.6, 4.6, -3.4>
  look_at  <0, 0.6, 1.8>
  angle 52
}

// in front of the box and above it: the shadow lies on the floor behind
light_source {
  <-1.5, 5, -4> color rgb 1.1
  // an area light: soft shadows, as a lighting artist would set it
  #if (Area) area_light <0.8, 0, 0>, <0, 0.8, 0>, 5, 5 adaptive 1 circular orient #end
  #if (!Shadows) shadowless #end
}

#include "room.inc"
#include "box.inc"

object {
  room_mesh
  pigment { color rgb <0.85, 0.85, 0.8> }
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

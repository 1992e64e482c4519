// SPDX-License-Identifier: GPL-3.0-or-later
// object-shadow: a chair (a box) and a stool (a cylinder) on the floor of
// a studio cove, one light, their shadows overlapping on the floor.  The
// edit drags the chair's shadow up the wall and leaves the stool's where
// it is, even where the two overlap: `shadow light 1 object Chair`.
//
//   scripts/example object-shadow        (before.png, after.png in out/)
//
// Render it yourself:
//   drape bake scene.pov --only Room --points 20000 -o object-shadow.vdb
//   povray-drape +Iscene.pov +W640 +H480 Declare=Drape=1
#version 3.7;
#ifndef (Drape)   #declare Drape = 1;   #end // 0: the unedited render
#ifndef (Shadows) #declare Shadows = 1; #end // 0: no shadows (tests)
#ifndef (Only)    #declare Only = 0;    #end // 1: the chair alone, 2: the stool alone (tests)

global_settings { assumed_gamma 1.0 }
background { color rgb <0.6, 0.7, 0.9> }

camera {
  location <2.6, 4.6, -3.4>
  look_at  <0, 0.6, 1.8>
  angle 52
}

light_source {
  <-1.5, 5, -4> color rgb 1.1
  area_light <0.6, 0, 0>, <0, 0.6, 0>, 3, 3 adaptive 1 circular orient
  #if (!Shadows) shadowless #end
}

// the floor y = 0 curves up into the back wall z = 3 with radius 0.8
#declare Room = merge {
  box { <-3, -0.5, -2>, <3, 0, 3.5> }
  box { <-3, -0.5, 3>, <3, 4, 3.5> }
  difference {
    box { <-3, -0.01, 2.2>, <3, 0.8, 3.01> }
    cylinder { <-3.1, 0.8, 2.2>, <3.1, 0.8, 2.2>, 0.8 }
  }
}
#declare Chair = box { <-0.7, 0, -0.2>, <0.1, 1.3, 0.5> }
#declare Stool = cylinder { <0.75, 0, 1.1>, <0.75, 0.55, 1.1>, 0.3 }

object {
  Room
  pigment { color rgb <0.85, 0.85, 0.8> }
  finish { ambient 0.12 diffuse 0.85 }
}
#if (Only != 2)
object {
  Chair
  pigment { color rgb <0.75, 0.25, 0.15> }
  finish { ambient 0.12 diffuse 0.85 }
}
#end
#if (Only != 1)
object {
  Stool
  pigment { color rgb <0.25, 0.45, 0.75> }
  finish { ambient 0.12 diffuse 0.85 }
}
#end

#if (Drape)
  #include "edits.drape"
#end

// SPDX-License-Identifier: GPL-3.0-or-later
// shadow-wall (paper Fig. 3): a box on a floor in front of a wall; its
// shadow falls on the floor behind it.  The edit drags that shadow up onto
// the wall without moving the light or the box.  A plain POV-Ray scene:
// the studio cove is CSG of boxes and a cylinder, baked as POV-Ray itself
// sees it (drape bake scene.pov --only Room: the box only casts the shadow).
//
//   scripts/example shadow-wall          (before.png, after.png in out/)
//
// Render it yourself:
//   drape bake scene.pov --only Room --points 20000 -o shadow-wall.vdb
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

// a photo studio's cove: the floor y = 0 curves up into the back wall
// z = 3 with radius 0.8
#declare Room = merge {
  box { <-3, -0.5, -2>, <3, 0, 3.5> }
  box { <-3, -0.5, 3>, <3, 4, 3.5> }
  difference {
    box { <-3, -0.01, 2.2>, <3, 0.8, 3.01> }
    cylinder { <-3.1, 0.8, 2.2>, <3.1, 0.8, 2.2>, 0.8 }
  }
}
object {
  Room
  pigment { color rgb <0.85, 0.85, 0.8> }
  finish { ambient 0.12 diffuse 0.85 }
}
box {
  <-0.5, 0, 0>, <0.5, 1, 1>
  pigment { color rgb <0.75, 0.25, 0.15> }
  finish { ambient 0.12 diffuse 0.85 }
}

#if (Drape)
  #include "edits.drape"
#end

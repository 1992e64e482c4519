// SPDX-License-Identifier: GPL-3.0-or-later
// object-reflection: a red ball and a blue block stand on a dark mirror
// floor (a plane).  The edit slides the ball's reflection over the floor
// to the right and leaves the block's where it is: `reflection object
// Ball`.  The block names no bake: povray-drape bakes the floor at the
// first render (DRAPE_BAKE_OPTIONS="only=Floor", as bake.opts says).
//
//   scripts/example object-reflection    (before.png, after.png in out/)
#version 3.7;
#ifndef (Drape)  #declare Drape = 1;  #end // 0: the unedited render
#ifndef (Mirror) #declare Mirror = 1; #end // 0: a matte floor (tests)
#ifndef (Only)   #declare Only = 0;   #end // 1: the ball alone, 2: the block alone, 3: neither (tests)

global_settings { assumed_gamma 1.0 }
background { color rgb <0.3, 0.35, 0.45> }

camera {
  location <0, 2.4, -3.2>
  look_at  <0, 0.3, 1.2>
  angle 50
}
light_source { <-3, 6, -4> color rgb 1.0 }

#declare Floor = plane { y, 0 }
#declare Ball = sphere { <-0.7, 0.45, 1.6>, 0.45 }
#declare Block = box { <0.2, 0, 2.0>, <1.0, 0.8, 2.8> }

object {
  Floor
  pigment { color rgb <0.12, 0.12, 0.14> }
  finish { ambient 0.1 diffuse 0.5 #if (Mirror) reflection 0.8 #end }
}
#if (Only = 0 | Only = 1)
object {
  Ball
  pigment { color rgb <0.85, 0.12, 0.08> }
  finish { ambient 0.15 diffuse 0.8 }
}
#end
#if (Only = 0 | Only = 2)
object {
  Block
  pigment { color rgb <0.15, 0.3, 0.8> }
  finish { ambient 0.15 diffuse 0.8 }
}
#end

// where the camera sees the ball's reflection on the floor, and where the
// edit moves it to: over the block's reflection
#declare Source = <-0.59, 0, 0.84>;
#declare Target = <0.3, 0, 0.75>;

#if (Drape)
  drape {
    reflection object Ball
    drag Source, Target
    region { Source, 2 }
  }
#end

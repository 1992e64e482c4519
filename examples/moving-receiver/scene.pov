// SPDX-License-Identifier: GPL-3.0-or-later
// moving-receiver: an edit that rides on a moving object.  A crate slides
// across the floor and turns as the clock runs from 0 to 1; the red spot of
// its solid texture is dragged across its top to the front left corner at
// the first frame (clock 0), and stays there on the crate in every frame: the
// scene is baked and solved once, as it stands at the first frame, and a
// shading point on the crate is carried back by the crate's own motion.
//
//   scripts/example moving-receiver      (frame0.png .. frame2.png)
#version 3.7;
#ifndef (Drape)    #declare Drape = 1;    #end
#ifndef (Spotless) #declare Spotless = 0; #end // 1: no spot (tests)
#ifndef (Still)    #declare Still = 0;    #end // 1: the crate stands (bench/render)

global_settings { assumed_gamma 1.0 }
background { color rgb <0.6, 0.7, 0.9> }

camera {
  location <0.6, 2.8, -3.4>
  look_at  <0.6, 0.45, 0.1>
  angle 55
}
light_source { <-3, 6, -4> color rgb 1.1 }

#declare Floor = plane { y, 0 }
object { Floor pigment { color rgb <0.85, 0.85, 0.8> } finish { ambient 0.12 diffuse 0.85 } }

// the crate's red spot, centred on its top at Source (written where the
// crate stands at the first frame, as the motion below carries the whole
// object, its texture with it)
#declare Source = <0.15, 1, 0.1>;
#declare Red = <0.8, 0.1, 0.1>;
#if (Spotless) #declare Red = <0.9, 0.9, 0.85>; #end
#declare Crate = box {
  <-0.5, 0, -0.5>, <0.5, 1, 0.5>
  pigment {
    spherical
    color_map { [0 color rgb <0.9, 0.9, 0.85>] [0.55 color rgb <0.9, 0.9, 0.85>]
                [0.6 color rgb Red] [1 color rgb Red] }
    scale 0.3
    translate Source
  }
  finish { ambient 0.15 diffuse 0.8 }
}
// the motion: 30 degrees about the crate's axis and 1.2 along x
#declare Turn = 30;
#declare Slide = <1.2, 0, 0>;
#if (Still) #declare Turn = 0; #declare Slide = <0, 0, 0>; #end
object { Crate rotate y * Turn * clock translate Slide * clock }

// the edit, written at the first frame: the spot to the top's front left
#declare Target = <-0.2, 1, -0.2>;
#if (Drape)
  drape {
    texture
    drag Source, Target
    region { <0, 1, -0.05>, 0.5 }
  }
#end

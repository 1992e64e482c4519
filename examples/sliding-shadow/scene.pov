// SPDX-License-Identifier: GPL-3.0-or-later
// sliding-shadow: a box slides along the floor of a studio cove and turns
// as the clock runs from 0 to 1.  Its shadow, which falls on the floor
// behind it, is dragged up onto the still back wall at the first frame
// (clock 0), and `follow Box` keeps the edit where it put it relative to
// the box: in every frame the wall shows the shadow where the box's motion
// carries the first frame's.  The room is baked once, as it stands; the
// drag's handles ride with the box and the edit is solved per frame.
//
//   scripts/example sliding-shadow       (frame0.png .. frame2.png)
#version 3.7;
#ifndef (Drape)   #declare Drape = 1;   #end // 0: the unedited frames
#ifndef (Shadows) #declare Shadows = 1; #end // 0: no shadows (tests)
#ifndef (Follow)  #declare Follow = 1;  #end // 0: the edit stays put (tests)

global_settings { assumed_gamma 1.0 }
background { color rgb <0.6, 0.7, 0.9> }

camera {
  location <2.6, 4.6, -3.4>
  look_at  <0.3, 0.6, 1.8>
  angle 54
}

// in front of the box and above it: the shadow lies on the floor behind
light_source {
  <-1.5, 5, -4> color rgb 1.1
  area_light <0.8, 0, 0>, <0, 0.8, 0>, 5, 5 adaptive 1 circular orient
  #if (!Shadows) shadowless #end
}

// a photo studio's cove: the floor y = 0 curves up into the back wall
// z = 3 with radius 0.8; it stands still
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

// the box, written where it stands at the first frame
#declare Box = box {
  <-0.5, 0, 0>, <0.5, 1, 1>
  pigment { color rgb <0.75, 0.25, 0.15> }
  finish { ambient 0.12 diffuse 0.85 }
}
// the motion: Turn degrees about the box's own vertical axis (through
// Centre) and Slide along the wall
#declare Centre = <0, 0, 0.5>;
#declare Turn = 10;
#declare Slide = <1, 0, 0>;
object { Box translate -Centre rotate y * Turn * clock translate Centre + Slide * clock }

// the edit, written at the first frame: the floor behind the box (Grab)
// goes up the wall (Target), as in examples/shadow-wall
#declare Grab = <0, 0, 1.6>;
#declare Target = <0, 1.3, 3>;
#if (Drape)
  drape {
    shadow light 1
    #if (Follow) follow Box #end
    drag Grab, Target
    region { <0, 0.8, 2.4>, 4.5 }
  }
#end

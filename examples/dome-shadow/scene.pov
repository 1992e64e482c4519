// SPDX-License-Identifier: GPL-3.0-or-later
// dome-shadow: a post's shadow on a floor, dragged up onto a dome that
// rises from the floor, an object the post does not shade (the scene-bake
// issue's "from one object to another").  A plain POV-Ray scene: a plane
// and a sphere sunk into it.  The bake leaves out what each hides of the
// other (the floor inside the ball, the ball under the floor), so the two
// objects meet at a crease, as a floor and a wall of one mesh do.
//
//   scripts/example dome-shadow          (before.png, after.png in out/)
//
// Render it yourself:
//   drape bake scene.pov --only Floor,Dome --box -2,-0.1,-1.5,2.5,1,2 -o dome-shadow.vdb
//   povray-drape +Iscene.pov +W640 +H480 Declare=Drape=1
#version 3.7;
#ifndef (Drape)   #declare Drape = 1;   #end // 0: the unedited render
#ifndef (Shadows) #declare Shadows = 1; #end // 0: no shadows (tests)

global_settings { assumed_gamma 1.0 }
background { color rgb <0.6, 0.7, 0.9> }

camera {
  location <0.9, 2.4, -3.2>
  look_at  <0.75, 0.15, 0.1>
  angle 36
}

// low, from the right: the post's shadow falls on the floor towards the
// dome, short of it
light_source {
  <4, 3, -1> color rgb 1.1
  #if (!Shadows) shadowless #end
}

#declare Floor = plane { y, 0 }
// a ball sunk into the floor: the dome is the part above it
#declare Dome = sphere { <0, -0.35, 0>, 0.6 }

object {
  Floor
  pigment { color rgb <0.85, 0.85, 0.8> }
  finish { ambient 0.12 diffuse 0.85 }
}
object {
  Dome
  pigment { color rgb <0.45, 0.6, 0.85> }
  finish { ambient 0.12 diffuse 0.85 }
}
// the post casts the shadow; it is not baked
box {
  <1.3, 0, -0.15>, <1.6, 0.4, 0.15>
  pigment { color rgb <0.75, 0.25, 0.15> }
  finish { ambient 0.12 diffuse 0.85 }
}

#if (Drape)
  #include "edits.drape"
#end

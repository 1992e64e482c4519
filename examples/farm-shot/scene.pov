// SPDX-License-Identifier: GPL-3.0-or-later
// farm-shot: an eight-frame shot for `drape farm`.  A plain POV-Ray scene
// (a cove of CSG, a box, a sphere) whose drape block names no bake: the
// farm's bake job bakes it once into drape-cache/ and every frame reads
// that bake.  The drag follows clock: the box's shadow slides across the
// floor and up the cove as the shot runs.
//
//   cd examples/farm-shot && drape farm submit shot.ini
//   povray-drape shot.ini +WT1            (the same frames, locally)
#version 3.7;
global_settings { assumed_gamma 1.0 }
background { color rgb <0.6, 0.7, 0.9> }

camera {
  location <2.6, 4.6, -3.4>
  look_at  <0, 0.6, 1.8>
  angle 52
}
light_source { <-1.5, 5, -4> color rgb 1.1 }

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
#declare Block = box { <-0.35, 0, 0.4>, <0.35, 0.9, 1.0> }
object { Block pigment { color rgb <0.75, 0.25, 0.15> } }
sphere { <1.6, 0.45, 0.2>, 0.45 pigment { color rgb <0.3, 0.45, 0.8> } }

// the shadow's middle, carried 1.3 units to the right and up the cove
#declare Grab = <0, 0, 1.6>;
drape {
  shadow light 1
  drag Grab, Grab + <0.9 * clock, 0, 0.9 * clock>
  region { <0.3, 0, 2.2>, 1.15 }  // clear of the box: the floor and the cove move
}

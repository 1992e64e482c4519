// SPDX-License-Identifier: GPL-3.0-or-later
// object-caustic: a polished metal ring and a glass ball on a floor, one
// low light; both focus it into caustics (photons).  The edit drags the
// ring's caustic to the ring's centre and leaves the ball's where it is:
// `caustic object Ring`.  The block names no bake: povray-drape bakes the
// floor at the first render (bake.opts).
//
//   scripts/example object-caustic      (before.png, after.png in out/)
#version 3.7;
#ifndef (Drape)   #declare Drape = 1;   #end // 0: the unedited render
#ifndef (Photons) #declare Photons = 1; #end // 0: no photons (tests)
#ifndef (Only)    #declare Only = 0;    #end // 1: the ring alone, 2: the ball alone (tests)

global_settings {
  assumed_gamma 1.0
  #if (Photons) photons { spacing 0.008 autostop 0 } #end
}
background { color rgb <0.2, 0.22, 0.26> }

camera {
  location <0.3, 3.4, -2.6>
  look_at  <0.3, 0, 0.2>
  angle 52
}
light_source { <-6, 2.2, -1> color rgb 1.3 }

#declare Floor = plane { y, 0 }
#declare Ring = difference {
  cylinder { <0, 0, 0>, <0, 0.3, 0>, 0.7 }
  cylinder { <0, -0.01, 0>, <0, 0.31, 0>, 0.67 }
  translate <-0.5, 0, 0>
}
#declare Ball = sphere { <1.2, 0.3, 0.1>, 0.3 }

object {
  Floor
  pigment { color rgb <0.55, 0.5, 0.45> }
  finish { ambient 0.05 diffuse 0.7 }
}
#if (Only != 2)
object {
  Ring
  pigment { color rgb <0.9, 0.85, 0.7> }
  finish { ambient 0 diffuse 0.05 reflection { 0.95 metallic } specular 0.6 roughness 0.01 }
  photons { target reflection on refraction off }
}
#end
#if (Only != 1)
object {
  Ball
  pigment { color rgbf <1, 1, 1, 0.95> }
  finish { ambient 0 diffuse 0 specular 0.6 roughness 0.01 }
  interior { ior 1.5 }
  photons { target reflection off refraction on }
}
#end

// the cusp of the ring's caustic, and where the edit drags it
#declare Source = <-0.185, 0, 0>;
#declare Target = <-0.5, 0, 0.2>;

#if (Drape)
  drape {
    caustic object Ring
    drag Source, Target
    region { <0, 0, 0>, 2 }
  }
#end

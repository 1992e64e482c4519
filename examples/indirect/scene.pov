// SPDX-License-Identifier: GPL-3.0-or-later
// indirect (paper Fig. 6): a low table (a slab on four legs) under a bright
// sky; the sky's light reaches the floor under it only from the sides, so
// radiosity leaves a soft dark patch there, the indirect shadow.  The edit
// pulls that patch out onto the floor in front of the table; the sun's
// direct shadow, behind the table, does not move.  Where the legs stand,
// the floor sees no light at all: the moved patch carries their dark
// footprints along.
//
//   scripts/example indirect            (before.png, after.png in out/)
#version 3.7;
#ifndef (Drape)     #declare Drape = 1;     #end // 0: the unedited render
#ifndef (Radiosity) #declare Radiosity = 1; #end // 0: direct light only (tests)

global_settings {
  assumed_gamma 1.0
  #if (Radiosity)
    radiosity {
      pretrace_start 0.08 pretrace_end 0.02
      count 120 error_bound 0.6 recursion_limit 1
      nearest_count 8 low_error_factor 0.8
    }
  #end
}
sky_sphere { pigment { color rgb <0.75, 0.8, 0.9> } }

camera {
  location <0, 1.9, -4.4>
  look_at  <0, 0.25, 0>
  angle 50
}
// a weak sun, high in front: its shadow falls behind the table
light_source { <1, 6, -5> color rgb 0.4 }

#include "floor.inc"

object {
  floor_mesh
  pigment { color rgb 0.8 }
  finish { ambient 0 diffuse 0.8 }
}
union {
  box { <-0.9, 0.55, -0.6>, <0.9, 0.65, 0.6> }
  #for (i, 0, 3)
    box { <-0.03, 0, -0.03>, <0.03, 0.55, 0.03>
          translate <(i < 2 ? -0.8 : 0.8), 0, (mod(i, 2) = 0 ? -0.5 : 0.5)> }
  #end
  pigment { color rgb <0.7, 0.3, 0.2> }
  finish { ambient 0 diffuse 0.8 }
}

// the middle of the indirect shadow, and where the edit pulls it to
#declare Source = <0, 0, 0>;
#declare Target = <0, 0, -1.2>;

#if (Drape)
  drape {
    bake "indirect.vdb"
    indirect
    drag Source, Target
    region { Source, 3 }
  }
#end

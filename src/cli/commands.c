/* SPDX-License-Identifier: GPL-3.0-or-later */
#include "cli.h"

#include <stddef.h>

int cli_bake(int argc, char **argv);
int cli_info(int argc, char **argv);
int cli_export(int argc, char **argv);
int cli_solve(int argc, char **argv);
int cli_remap(int argc, char **argv);
int cli_viz(int argc, char **argv);
int cli_mesh2pov(int argc, char **argv);
int cli_farm(int argc, char **argv);

const cli_command cli_commands[] = {
    {"bake", "bake a POV-Ray scene or meshes into an offset grid and points",
     cli_bake},
    {"info", "describe a bake (.vdb)", cli_info},
    {"export", "write a bake as standard OpenVDB grids, for Houdini or Blender",
     cli_export},
    {"solve", "solve drape { } edits on a bake's deformation points",
     cli_solve},
    {"remap", "map points through a solution's inverse map (g^-1)", cli_remap},
    {"viz", "draw a solution's deformation field to a PNG", cli_viz},
    {"mesh2pov", "write a mesh as a POV-Ray mesh2 with normals", cli_mesh2pov},
    {"farm", "render an edited animation on a Slurm cluster", cli_farm},
    {NULL, NULL, NULL}};

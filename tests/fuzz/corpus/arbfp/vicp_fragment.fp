!!ARBfp1.0
# Weiler, Kraus & Ertl 2002 §8, the per-fragment form (vicp/fragment; docs papers.md §1):
# one fragment of a front face, with the inputs of vicp_fragment.vp (perspective-correct):
#   fragment.texcoord[0] = (r_0, r_1, r_2, s_f)  plane ratios of the three other faces, the
#                                                front scalar's table coordinate
#   fragment.texcoord[1] = (P, g·P·alpha_g)      eye vector x - e (perspective) or d
#                                                (orthographic), gradient term
#   fragment.texcoord[2].x = q                   the tet's longest edge
#   fragment.color       = depth cue, or the halved isosurface shade (vicp_gf3.vp's COL0)
# Per face the ray parameter in units of |P| is kappa_i = r_i / (1 - r_i) (perspective) or
# r_i (orthographic, |P| = 1); faces with kappa_i <= 0 are entering (or hold the fragment,
# kappa = 0 on a shared edge, where the GeForce3 form has its Fig. 7 seam) and are replaced
# by K; the exit is the smallest of the rest, taken exactly with MIN. No positive candidate
# (a ray grazing a silhouette vertex) gives l = 0. kappa is clamped to q/|P|: no chord of
# the tet is longer than its longest edge q, and a face seen almost edge on (N(E) ~ 0, its
# ratio ill-conditioned in fp32) could otherwise give a far too long one at a sliver
# fragment. Then l = kappa·|P|, and in table
# coordinates s_b = s_f + (g·P·alpha_g)·kappa (their eq. 1 with d = P/|P|).
# The #if/#endif lines select the variant (tetra::selectProgramText); to the assembler they
# are comments:
#   proj  = perspective | orthographic
#   model = emission | absorption | mip | emission_absorption | isosurface | thickness
#   table = 2d | 3d | none
# Parameters:
#   program.local[0]  (kappa_l, beta_l, -, -): length coordinate l·kappa_l + beta_l
#   program.local[1]  per-channel colour scale: the table's scale (emission, mip, EA), 2 for
#                     the halved isosurface shade, 1/l_max for the thickness image
# Textures: texture[0] the pre-integrated table (2D (s_f, s_b) or 3D (s_f, s_b, length)).
# Output per model (blending as vicp/gf3, tetra/vicp_render.cpp):
#   emission   (table.rgb · scale · l · cue, 0)    absorption  (0, 0, 0, table.a)
#   mip, EA    (table.rgb · scale · cue, table.a)  isosurface  (table.rgb · 2 · shade, table.a)
#   thickness  (l / l_max, .., .., 1)
PARAM lMap = program.local[0];
PARAM cScale = program.local[1];
PARAM k = { 1, 0, 1099511627776, 0 };
TEMP r, t, m, c, col;
MOV r, fragment.texcoord[0];
#if proj=perspective
SUB t.xyz, k.x, r;
RCP t.x, t.x;
RCP t.y, t.y;
RCP t.z, t.z;
MUL t.xyz, r, t;
#endif
#if proj=orthographic
MOV t.xyz, r;
#endif
# positive minimum: kappa_i <= 0 (or NaN) -> K
CMP t.xyz, -t, t, k.z;
MIN m.x, t.x, t.y;
MIN m.x, m.x, t.z;
SUB m.y, m.x, k.z;
CMP m.x, m.y, m.x, k.y;
# l = kappa·|P| -> c.w
#if proj=perspective
DP3 m.z, fragment.texcoord[1], fragment.texcoord[1];
RSQ m.w, m.z;
MUL m.y, fragment.texcoord[2].x, m.w;
MIN m.x, m.x, m.y;
MUL m.z, m.z, m.w;
MUL c.w, m.x, m.z;
#endif
#if proj=orthographic
MIN m.x, m.x, fragment.texcoord[2].x;
MOV c.w, m.x;
#endif
MOV c.x, r.w;
MAD c.y, fragment.texcoord[1].w, m.x, r.w;
MAD c.z, c.w, lMap.x, lMap.y;
#if table=2d
TEX col, c, texture[0], 2D;
#endif
#if table=3d
TEX col, c, texture[0], 3D;
#endif
#if table=none
MOV col, k.x;
#endif
#if model=emission|thickness
MUL col.xyz, col, c.w;
#endif
#if model=emission
MOV col.w, k.y;
#endif
#if model=absorption
MOV col.xyz, k.y;
#endif
MUL col.xyz, col, cScale;
MUL result.color.xyz, col, fragment.color;
MOV result.color.w, col.w;
END

!!ARBfp1.0
# Kraus, Qiao & Ebert 2004 §2.3, §3, §4.2: one fragment of the front triangle of a small
# tetrahedron (inputs from kraus.vp, interpolated linearly because that program writes w = 1).
# The #if/#endif lines select the variant (tetra::selectProgramText); to the assembler they
# are comments:
#   interp    = perspective | screen   divide the interpolated attributes back by 1/w, or not
#   thickness = exact | approx         l = |e_b − e_f| in eye space, or |z_b − z_f|
#   scale     = uniform | log          length axis of the table (tetra/preint.h, eq. 1)
#   lut       = single | hilo          one RGBA 3D lookup, or two HILO lookups (R,G)+(B,A)
#   dither    = none | alpha | rgb     randomized rounding of the 8-bit output (§4.2)
#
# Parameters:
#   program.local[0]  (A, B, -, -): table coordinate of a scalar s is s·A + B (texel centres)
#   program.local[1]  uniform: (k, 1/(2n), -, -): coordinate l·k + 1/(2n), k = (n−1)/(n·l_max)
#                     log:     (1/Δl, 1/n, 1/(2n), -): eq. 1, Δl = 2^−(n−2)·l_max
#   program.local[2]  per-channel scale: table value = texel value × scale
#   program.local[3]  dither: (1/noise width, 1/noise height, -, -)
# Textures: texture[0] 3D table (RGBA, or HILO (R, G)); texture[1] 3D HILO (B, A);
#           texture[2] 2D pseudo-random RGBA8 (NEAREST, REPEAT).
PARAM sMap = program.local[0];
PARAM lMap = program.local[1];
PARAM cScale = program.local[2];
PARAM k = { 0, 1, 255, 0.0039215686274509803 };
TEMP w, s, ef, eb, d, c, col;
#if interp=perspective
RCP w.x, fragment.texcoord[0].z;
RCP w.y, fragment.texcoord[0].w;
MUL s.xy, fragment.texcoord[0], w;
MUL ef.xyz, fragment.texcoord[1], w.x;
MUL eb.xyz, fragment.texcoord[2], w.y;
#endif
#if interp=screen
MOV s.xy, fragment.texcoord[0];
MOV ef.xyz, fragment.texcoord[1];
MOV eb.xyz, fragment.texcoord[2];
#endif
# thickness l -> c.w
#if thickness=exact
SUB d.xyz, eb, ef;
DP3 d.w, d, d;
RSQ d.w, d.w;
RCP c.w, d.w;
#endif
#if thickness=approx
SUB d.x, eb.z, ef.z;
ABS c.w, d.x;
#endif
MAD c.xy, s, sMap.x, sMap.y;
#if scale=uniform
MAD c.z, c.w, lMap.x, lMap.y;
#endif
#if scale=log
MUL d.x, c.w, lMap.x;
LG2 d.y, d.x;
MAX d.y, d.y, k.x;
MIN d.x, d.x, k.y;
ADD d.x, d.x, d.y;
MAD c.z, d.x, lMap.y, lMap.z;
#endif
#if lut=single
TEX col, c, texture[0], 3D;
#endif
#if lut=hilo
TEX col, c, texture[0], 3D;
TEX d, c, texture[1], 3D;
MOV col.zw, d.xxxy;
#endif
MUL col, col, cScale;
#if dither=none
MOV result.color, col;
#endif
#if dither=alpha|rgb
# Two lookups of the noise texture: at the pixel, then offset by the table coordinate, so
# cells covering the same pixel get independent thresholds.
PARAM noise = program.local[3];
PARAM bytes = { 0.99609375, 0.0038909912109375, 0, 0 };
TEMP q, u;
MUL q.xy, fragment.position, noise;
TEX u, q, texture[2], 2D;
MAD q.xy, c, k.z, u;
TEX u, q, texture[2], 2D;
#endif
#if dither=alpha
# u = r·255/256 + g·255/65536: uniform on the 65536-step grid of [0, 1); round 255a up
# with probability frac(255a).
DP3 u.x, u, bytes;
MUL q.x, col.w, k.z;
FLR q.y, q.x;
SUB q.z, q.x, q.y;
SLT q.w, u.x, q.z;
ADD q.x, q.y, q.w;
MOV result.color.xyz, col;
MUL result.color.w, q.x, k.w;
#endif
#if dither=rgb
# One byte per channel: u_c = byte·255/256, uniform on the 256-step grid of [0, 1).
MUL u.xyz, u, bytes.x;
MUL q.xyz, col, k.z;
FLR d.xyz, q;
SUB q.xyz, q, d;
SLT q.xyz, u, q;
ADD q.xyz, d, q;
MUL result.color.xyz, q, k.w;
MOV result.color.w, col.w;
#endif
END

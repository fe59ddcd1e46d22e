!!ARBfp1.0
# Alpha dithering of Kraus, Qiao & Ebert 2004, §4.2: instead of rounding the opacity a to the
# nearest 8-bit value, store floor(255a)/255 or ceil(255a)/255 and round up with probability
# frac(255a), so the expected stored value is a (no banding from systematic quantisation).
#
# Inputs:
#   fragment.texcoord[0].x   the opacity a to store (any value in [0, 1])
#   fragment.color.rgb       passed through to result.color.rgb
#   texture[1], 2D           pseudo-random RGBA8 texture (NEAREST, REPEAT); r and g are two
#                            independent uniform bytes, combined into u = r·255/256 + g·255/65536,
#                            a uniform value on the 65536-step grid of [0, 1)
#   program.local[0].xy      1 / (width, height) of the noise texture: texel = window pixel
# Output: result.color = (fragment.color.rgb, (floor(255a) + [u < frac(255a)]) / 255)
PARAM noiseScale = program.local[0];
PARAM bytes = {0.99609375, 0.003890991210937500, 0, 0};   # 255/256, 255/65536
PARAM k255 = {255, 0.003921568627450980, 0, 0};            # 255, 1/255
TEMP coord, noise, q;
MUL coord.xy, fragment.position, noiseScale;
MOV coord.zw, bytes.z;
TEX noise, coord, texture[1], 2D;
DP3 noise.x, noise, bytes;                  # u in [0, 1)
MUL q.x, fragment.texcoord[0].x, k255.x;    # 255a
FLR q.y, q.x;                               # k = floor(255a)
SUB q.z, q.x, q.y;                          # frac(255a)
SLT q.w, noise.x, q.z;                      # 1 with probability frac(255a)
ADD q.x, q.y, q.w;                          # k or k + 1
MOV result.color.xyz, fragment.color;
MUL result.color.w, q.x, k255.y;            # (k + up) / 255
END

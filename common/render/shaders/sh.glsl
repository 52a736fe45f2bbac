// Real spherical harmonics up to degree 3, as the INRIA rasterizer (and common/splat) evaluates
// them. Coefficients are stored per Gaussian as [k][channel], k < (degree + 1)^2, padded to
// whole RGBA texels (shStride floats a Gaussian; the renderer's upload pads the same).
#define MAX_SH_TEXELS 12u
uint shStride(uint degree) { return (3u * (degree + 1u) * (degree + 1u) + 3u) & ~3u; }
const float SH_C0 = 0.28209479177387814;
const float SH_C1 = 0.4886025119029199;
const float SH_C2[5] = float[5](1.0925484305920792, -1.0925484305920792, 0.31539156525252005,
                                -1.0925484305920792, 0.5462742152960396);
const float SH_C3[7] = float[7](-0.5900435899266435, 2.890611442640554, -0.4570457994644658,
                                0.3731763325901154, -0.4570457994644658, 1.445305721320277,
                                -0.5900435899266435);

vec3 shCoefficient(uint base, uint k);  // defined by the including shader

vec3 evalSH(uint degree, uint base, vec3 dir) {
  vec3 c = SH_C0 * shCoefficient(base, 0u);
  if (degree > 0u) {
    float x = dir.x, y = dir.y, z = dir.z;
    c += -SH_C1 * y * shCoefficient(base, 1u) + SH_C1 * z * shCoefficient(base, 2u) -
         SH_C1 * x * shCoefficient(base, 3u);
    if (degree > 1u) {
      float xx = x * x, yy = y * y, zz = z * z, xy = x * y, yz = y * z, xz = x * z;
      c += SH_C2[0] * xy * shCoefficient(base, 4u) + SH_C2[1] * yz * shCoefficient(base, 5u) +
           SH_C2[2] * (2.0 * zz - xx - yy) * shCoefficient(base, 6u) +
           SH_C2[3] * xz * shCoefficient(base, 7u) + SH_C2[4] * (xx - yy) * shCoefficient(base, 8u);
      if (degree > 2u) {
        c += SH_C3[0] * y * (3.0 * xx - yy) * shCoefficient(base, 9u) +
             SH_C3[1] * xy * z * shCoefficient(base, 10u) +
             SH_C3[2] * y * (4.0 * zz - xx - yy) * shCoefficient(base, 11u) +
             SH_C3[3] * z * (2.0 * zz - 3.0 * xx - 3.0 * yy) * shCoefficient(base, 12u) +
             SH_C3[4] * x * (4.0 * zz - xx - yy) * shCoefficient(base, 13u) +
             SH_C3[5] * z * (xx - yy) * shCoefficient(base, 14u) +
             SH_C3[6] * x * (xx - 3.0 * yy) * shCoefficient(base, 15u);
      }
    }
  }
  return max(c + 0.5, vec3(0.0));
}

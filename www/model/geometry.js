// Small linear algebra for drawing: quaternions, uncertainty ellipses, covariance projections.
// No DOM. (The metrics, NEES among them, are the library's: the wasm Runner's rows.)

/** Rotates v by the unit quaternion q = [w, x, y, z]: v' = v + 2w (q⃗ × v) + 2 q⃗ × (q⃗ × v). */
export function rotate(q, v) {
  const [w, x, y, z] = q;
  const tx = 2 * (y * v[2] - z * v[1]);
  const ty = 2 * (z * v[0] - x * v[2]);
  const tz = 2 * (x * v[1] - y * v[0]);
  return [
    v[0] + w * tx + (y * tz - z * ty),
    v[1] + w * ty + (z * tx - x * tz),
    v[2] + w * tz + (x * ty - y * tx),
  ];
}

/**
 * The ellipse {x : (x − μ)ᵀ C⁻¹ (x − μ) = k²} of a 2×2 covariance C = [[a, b], [b, d]]:
 * the eigenvalues λ± = (a + d)/2 ± √(((a − d)/2)² + b²) are the variances along the principal
 * axes, the major axis makes the angle θ = ½ atan2(2b, a − d) with the first axis, and the
 * semi-axes are k √λ±. k = 2 gives the 2-σ ellipse. Returns null if C is not positive
 * semi-definite or not finite.
 */
export function ellipseFromCovariance(a, b, d, k = 2) {
  if (![a, b, d].every(Number.isFinite)) return null;
  const mean = (a + d) / 2;
  const radius = Math.hypot((a - d) / 2, b);
  const major = mean + radius;
  const minor = Math.max(mean - radius, 0);
  if (!(major >= 0)) return null;
  return { rx: k * Math.sqrt(major), ry: k * Math.sqrt(minor), angle: 0.5 * Math.atan2(2 * b, a - d) };
}

/**
 * Projects a 3×3 covariance P (rows) onto a view plane spanned by the unit vectors `right` and
 * `up`: with M the 2×3 matrix whose rows are right and up, the covariance of M p is M P Mᵀ.
 * Returns [a, b, d] of the 2×2 result [[a, b], [b, d]].
 */
export function projectCovariance(P, right, up) {
  const Pr = multiply3(P, right);
  const Pu = multiply3(P, up);
  return [dot(right, Pr), dot(right, Pu), dot(up, Pu)];
}

export function dot(a, b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

function multiply3(P, v) {
  return [dot(P[0], v), dot(P[1], v), dot(P[2], v)];
}

// Slider bounds: the range of one coordinate that stays inside the reachable workspace
// (spine length between its limits, spine angle under its limit, above the base plane)
// with the other two held where they are. The server's safety gate is the authority; these
// bounds only keep the sliders honest.

export function axisBounds(geometry, point, axis) {
  const rMin = geometry.spine_length_min_m;
  const rMax = geometry.spine_length_max_m;
  const tanB = Math.tan(geometry.spine_angle_max_rad);
  const [x, y, z] = point;
  if (axis === 2) {
    const h2 = x * x + y * y;
    const low = Math.max(Math.sqrt(Math.max(rMin * rMin - h2, 0)), Math.sqrt(h2) / tanB, 0.01);
    const high = Math.sqrt(Math.max(rMax * rMax - h2, 0));
    return high > low ? [low, high] : [low, low];
  }
  const other = axis === 0 ? y : x;
  const limit = Math.min(rMax * rMax - other * other - z * z, (z * tanB) ** 2 - other * other);
  const half = Math.sqrt(Math.max(limit, 0));
  return [-half, half];
}

export function clamp(value, [low, high]) {
  return Math.min(Math.max(value, low), high);
}

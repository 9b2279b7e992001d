#include "device/volume/volume.hpp"

namespace furrow {

vec3 Field::gradient(const vec3& p) const {
  const fx h = gradient_step();
  const fx inv = fx::from_int(1) / (h * 2);
  return {(value({p.x + h, p.y, p.z}) - value({p.x - h, p.y, p.z})) * inv,
          (value({p.x, p.y + h, p.z}) - value({p.x, p.y - h, p.z})) * inv,
          (value({p.x, p.y, p.z + h}) - value({p.x, p.y, p.z - h})) * inv};
}

fx Sphere::value(const vec3& p) const { return length(p - c_) - r_; }

vec3 Sphere::gradient(const vec3& p) const { return normalize(p - c_); }

Box Sphere::bounds() const {
  const vec3 r{r_, r_, r_};
  return {c_ - r, c_ + r};
}

fx Torus::value(const vec3& p) const {
  const vec3 d = p - c_;
  const fx ring = length(vec3{d.x, fx{}, d.z}) - R_;
  return length(vec3{ring, d.y, fx{}}) - r_;
}

Box Torus::bounds() const {
  const fx o = R_ + r_;
  return {c_ - vec3{o, r_, o}, c_ + vec3{o, r_, o}};
}

fx Csg::value(const vec3& p) const {
  const fx a = a_.value(p);
  const fx b = b_.value(p);
  switch (op_) {
    case CsgOp::unite: return fmin(a, b);
    case CsgOp::intersect: return fmax(a, b);
    default: return fmax(a, -b);
  }
}

Box Csg::bounds() const {
  const Box a = a_.bounds(), b = b_.bounds();
  switch (op_) {
    case CsgOp::unite:
      return {{fmin(a.lo.x, b.lo.x), fmin(a.lo.y, b.lo.y), fmin(a.lo.z, b.lo.z)},
              {fmax(a.hi.x, b.hi.x), fmax(a.hi.y, b.hi.y), fmax(a.hi.z, b.hi.z)}};
    case CsgOp::intersect:
      return {{fmax(a.lo.x, b.lo.x), fmax(a.lo.y, b.lo.y), fmax(a.lo.z, b.lo.z)},
              {fmin(a.hi.x, b.hi.x), fmin(a.hi.y, b.hi.y), fmin(a.hi.z, b.hi.z)}};
    default: return a;
  }
}

}  // namespace furrow

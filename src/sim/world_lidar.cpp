#include "world_lidar.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace lifelong_nav
{
namespace sim
{
namespace
{
// One lidar beam through Bullet's broadphase (the dynamic AABB tree culls the boxes), with an exact
// slab test against each candidate box in its own frame. Bullet's generic convex ray cast gives the same
// answer up to its margins but costs ~10x more, and the lidar is most of the simulator's time. The
// walls are one compound body: the beam then walks the compound's own AABB tree to its boxes.
struct BeamCallback : public btBroadphaseRayCallback
{
  btVector3 from, to;
  double fraction = 1.0;  // of the beam length, closest hit so far
  btAlignedObjectArray<const btDbvtNode*>& stack;

  BeamCallback(const btVector3& f, const btVector3& t, btAlignedObjectArray<const btDbvtNode*>& s)
    : from(f), to(t), stack(s)
  {
    btVector3 dir = to - from;
    dir.normalize();
    for (int i = 0; i < 3; ++i)
    {
      m_rayDirectionInverse[i] = dir[i] == btScalar(0) ? btScalar(BT_LARGE_FLOAT) : btScalar(1) / dir[i];
      m_signs[i] = m_rayDirectionInverse[i] < 0.0;
    }
    m_lambda_max = dir.dot(to - from);
  }

  void hitBox(const btTransform& t, const btBoxShape& box)
  {
    const btTransform inv = t.inverse();
    const btVector3 a = inv * from, b = inv * to, d = b - a;
    const btVector3 half = box.getHalfExtentsWithMargin();
    double t_in = 0.0, t_out = fraction;
    for (int i = 0; i < 3 && t_in <= t_out; ++i)
    {
      if (std::fabs(d[i]) < 1e-12)
      {
        if (a[i] < -half[i] || a[i] > half[i])
          return;
        continue;
      }
      double t0 = (-half[i] - a[i]) / d[i], t1 = (half[i] - a[i]) / d[i];
      if (t0 > t1)
        std::swap(t0, t1);
      t_in = std::max(t_in, t0);
      t_out = std::min(t_out, t1);
    }
    if (t_in <= t_out && t_in < fraction)
      fraction = t_in;
  }

  // Leaves of the compound's tree the beam passes; the compound body sits at the identity, so its
  // children's transforms are world transforms and the beam needs no change of frame.
  struct Children : public btDbvt::ICollide
  {
    BeamCallback& beam;
    const btCompoundShape& compound;
    Children(BeamCallback& b, const btCompoundShape& c) : beam(b), compound(c) {}
    void Process(const btDbvtNode* leaf) override
    {
      const btCollisionShape* child = compound.getChildShape(leaf->dataAsInt);
      if (child->getShapeType() == BOX_SHAPE_PROXYTYPE)
        beam.hitBox(compound.getChildTransform(leaf->dataAsInt), *static_cast<const btBoxShape*>(child));
    }
  };

  bool process(const btBroadphaseProxy* proxy) override
  {
    if ((proxy->m_collisionFilterGroup & kStaticGroup) == 0)
      return true;
    const auto* object = static_cast<const btCollisionObject*>(proxy->m_clientObject);
    if (const auto* box = dynamic_cast<const btBoxShape*>(object->getCollisionShape()))
      hitBox(object->getWorldTransform(), *box);
    else if (const auto* compound = dynamic_cast<const btCompoundShape*>(object->getCollisionShape()))
    {
      Children children(*this, *compound);
      const btVector3 zero(0, 0, 0);
      compound->getDynamicAabbTree()->rayTestInternal(compound->getDynamicAabbTree()->m_root, from, to,
                                                      m_rayDirectionInverse, m_signs, m_lambda_max, zero, zero,
                                                      stack, children);
    }
    return true;
  }
};
}  // namespace

void castLidar(const LidarConfig& lidar, const Pose2D& robot, btDbvtBroadphase& broadphase,
               btAlignedObjectArray<const btDbvtNode*>& stack, Rng& noise, std::vector<float>& ranges)
{
  ranges.resize(static_cast<size_t>(lidar.beams));
  const double c = std::cos(robot.yaw), s = std::sin(robot.yaw);
  const btVector3 from(robot.x + c * lidar.x - s * lidar.y, robot.y + s * lidar.x + c * lidar.y, lidar.z);
  const double step = 2.0 * M_PI / lidar.beams;
  for (int i = 0; i < lidar.beams; ++i)
  {
    const double a = robot.yaw + i * step;
    const btVector3 to = from + btVector3(std::cos(a), std::sin(a), 0) * lidar.range_max;
    BeamCallback cb(from, to, stack);
    broadphase.rayTest(from, to, cb);
    float r = std::numeric_limits<float>::infinity();
    if (cb.fraction < 1.0)
    {
      double d = cb.fraction * lidar.range_max;
      if (lidar.noise_stddev > 0.0)
        d += lidar.noise_stddev * noise.normal();
      if (d < lidar.range_min)
        r = -std::numeric_limits<float>::infinity();
      else if (d <= lidar.range_max)
        r = static_cast<float>(d);
    }
    ranges[static_cast<size_t>(i)] = r;
  }
}
}  // namespace sim
}  // namespace lifelong_nav

#include "lifelong_nav/sim/world.h"

#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <utility>

#include "lifelong_nav/rng.h"
#include "world_lidar.h"

namespace lifelong_nav
{
namespace sim
{
namespace
{
// Bullet rounds convex shapes by their margin; keep it small so walls are where the file says.
constexpr double kMaxMargin = 0.004;
// Overlap tolerance for spawning, teleporting and adding obstacles, m.
constexpr double kOverlapTolerance = 1e-4;

double yawOf(const btTransform& t)
{
  const btQuaternion q = t.getRotation();
  return std::atan2(2.0 * (q.w() * q.z() + q.x() * q.y()), 1.0 - 2.0 * (q.y() * q.y() + q.z() * q.z()));
}

btTransform planarTransform(double x, double y, double z, double yaw)
{
  btTransform t;
  t.setIdentity();
  t.setOrigin(btVector3(x, y, z));
  t.setRotation(btQuaternion(btVector3(0, 0, 1), yaw));
  return t;
}

// The robot's cylinder, with its bounding box grown by Bullet's contact breaking threshold. Bullet drops
// the contact manifold of a wall inside the compound as soon as the plain boxes stop overlapping, while a
// separate body keeps its manifold (and so its contact points) as long as the broadphase boxes, grown by
// that threshold, overlap. With the grown box a wall's manifold lives as long as it can hold a contact
// point (points live only within the contact breaking threshold, a few mm for this cylinder), as a
// separate wall body's did, so contacts begin and end as before (tested in world_test). The bounding
// sphere, which sets that threshold, stays the cylinder's own.
class RobotCylinder : public btCylinderShapeZ
{
public:
  explicit RobotCylinder(const btVector3& half_extents) : btCylinderShapeZ(half_extents) {}
  void getAabb(const btTransform& t, btVector3& aabb_min, btVector3& aabb_max) const override
  {
    btCylinderShapeZ::getAabb(t, aabb_min, aabb_max);
    const btVector3 pad(gContactBreakingThreshold, gContactBreakingThreshold, gContactBreakingThreshold);
    aabb_min -= pad;
    aabb_max += pad;
  }
  void getBoundingSphere(btVector3& center, btScalar& radius) const override
  {
    btTransform t;
    t.setIdentity();
    btVector3 aabb_min, aabb_max;
    btCylinderShapeZ::getAabb(t, aabb_min, aabb_max);
    radius = (aabb_max - aabb_min).length() * btScalar(0.5);
    center = (aabb_min + aabb_max) * btScalar(0.5);
  }
};

struct StaticBox
{
  BoxSpec spec;
  std::unique_ptr<btBoxShape> shape;
  std::unique_ptr<btRigidBody> body;
};

// Deepest penetration reported by a contact query.
struct DeepestContact : public btCollisionWorld::ContactResultCallback
{
  double min_distance = std::numeric_limits<double>::infinity();
  DeepestContact()
  {
    m_collisionFilterGroup = kRobotGroup;
    m_collisionFilterMask = kStaticGroup;
  }
  btScalar addSingleResult(btManifoldPoint& cp, const btCollisionObjectWrapper*, int, int,
                           const btCollisionObjectWrapper*, int, int) override
  {
    min_distance = std::min(min_distance, static_cast<double>(cp.getDistance()));
    return 0;
  }
};

// Throws ArgumentError for a robot, lidar, wall height or contact setting the world cannot be built with.
void validateConfig(const WorldConfig& config)
{
  config.robot.drive.validate();
  const auto& rc = config.robot;
  const auto& lc = config.lidar;
  if (!(std::isfinite(rc.radius) && rc.radius > 0 && std::isfinite(rc.height) && rc.height > 0 &&
        std::isfinite(rc.mass) && rc.mass > 0 && std::isfinite(rc.wheel_noise) && rc.wheel_noise >= 0))
    throw ArgumentError("robot: radius, height and mass must be finite and > 0, wheel_noise >= 0");
  if (!(lc.beams > 0 && std::isfinite(lc.range_min) && std::isfinite(lc.range_max) && lc.range_min >= 0 &&
        lc.range_max > lc.range_min && std::isfinite(lc.noise_stddev) && lc.noise_stddev >= 0 && std::isfinite(lc.x) &&
        std::isfinite(lc.y) && std::isfinite(lc.z)))
    throw ArgumentError("lidar: need beams > 0, 0 <= range_min < range_max, finite mount pose, noise_stddev >= 0");
  if (!(std::isfinite(config.wall_height) && config.wall_height > 0))
    throw ArgumentError("wall_height must be finite and > 0");
  if (!(config.contact.begin_distance >= 0 && config.contact.end_distance >= config.contact.begin_distance &&
        std::isfinite(config.contact.end_distance)))
    throw ArgumentError("contact: need 0 <= begin_distance <= end_distance");
}
}  // namespace

struct World::Impl
{
  WorldSpec spec;
  WorldConfig config;

  std::unique_ptr<btDefaultCollisionConfiguration> collision_config;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btDbvtBroadphase> broadphase;
  std::unique_ptr<btSequentialImpulseConstraintSolver> solver;
  std::unique_ptr<btDiscreteDynamicsWorld> world;

  // All walls are children of one static compound body (docs/sim.md: one body, not one per wall, keeps
  // Bullet's per-step cost independent of the map size); obstacles come and go, so each is its own body.
  std::vector<std::unique_ptr<btBoxShape>> wall_shapes;
  std::unique_ptr<btCompoundShape> walls_shape;
  std::unique_ptr<btRigidBody> walls;
  std::map<std::string, std::unique_ptr<StaticBox>> obstacles;
  std::unique_ptr<RobotCylinder> robot_shape;
  std::unique_ptr<btRigidBody> robot;

  BodyVelocity command;
  BodyVelocity drive;
  int64_t time_ns = 0;
  uint64_t steps = 0;
  Rng wheel_rng;
  Rng lidar_rng;
  btAlignedObjectArray<const btDbvtNode*> ray_stack;
  // What the robot touches: a body, and for the walls' compound the wall's child index (-1 otherwise).
  using Touch = std::pair<const btCollisionObject*, int>;
  std::set<Touch> touching;
  uint32_t contacts = 0;

  // Bodies must leave the Bullet world before either is destroyed (also when the constructor throws).
  ~Impl()
  {
    if (!world)
      return;
    if (robot)
      world->removeRigidBody(robot.get());
    if (walls)
      world->removeRigidBody(walls.get());
    for (auto& kv : obstacles)
      world->removeRigidBody(kv.second->body.get());
  }

  std::unique_ptr<btBoxShape> makeShape(const BoxSpec& b) const
  {
    const double h = config.wall_height;
    auto shape = std::make_unique<btBoxShape>(btVector3(0.5 * b.size_x, 0.5 * b.size_y, 0.5 * h));
    shape->setMargin(std::min(kMaxMargin, 0.25 * std::min({b.size_x, b.size_y, h})));
    return shape;
  }

  btTransform boxTransform(const BoxSpec& b) const
  {
    return planarTransform(b.x, b.y, 0.5 * config.wall_height, b.yaw);
  }

  std::unique_ptr<StaticBox> makeBox(const BoxSpec& b) const
  {
    auto box = std::make_unique<StaticBox>();
    box->spec = b;
    box->shape = makeShape(b);
    btRigidBody::btRigidBodyConstructionInfo info(0.0, nullptr, box->shape.get());
    info.m_startWorldTransform = boxTransform(b);
    info.m_friction = 0.0;
    info.m_restitution = 0.0;
    box->body = std::make_unique<btRigidBody>(info);
    return box;
  }

  void addStatic(StaticBox& box)
  {
    world->addRigidBody(box.body.get(), kStaticGroup, kRobotGroup | kRayGroup);
  }

  void removeStatic(StaticBox& box)
  {
    touching.erase({box.body.get(), -1});
    world->removeRigidBody(box.body.get());
  }

  btTransform robotTransform(const Pose2D& p) const
  {
    return planarTransform(p.x, p.y, 0.5 * config.robot.height, p.yaw);
  }

  Pose2D pose() const
  {
    const btTransform& t = robot->getWorldTransform();
    return {t.getOrigin().x(), t.getOrigin().y(), yawOf(t)};
  }

  // The steps of the constructor, in this order (bodies enter the Bullet world in it).
  void makeBulletWorld()
  {
    collision_config = std::make_unique<btDefaultCollisionConfiguration>();
    dispatcher = std::make_unique<btCollisionDispatcher>(collision_config.get());
    broadphase = std::make_unique<btDbvtBroadphase>();
    solver = std::make_unique<btSequentialImpulseConstraintSolver>();
    world = std::make_unique<btDiscreteDynamicsWorld>(dispatcher.get(), broadphase.get(), solver.get(),
                                                      collision_config.get());
    world->setGravity(btVector3(0, 0, 0));  // planar robot: the floor carries it, nothing falls
    world->setForceUpdateAllAabbs(false);   // walls never move: only the robot's AABB needs updating
  }

  void addWalls()
  {
    if (spec.walls.empty())
      return;
    walls_shape = std::make_unique<btCompoundShape>(true, static_cast<int>(spec.walls.size()));
    for (const auto& b : spec.walls)
    {
      wall_shapes.push_back(makeShape(b));
      walls_shape->addChildShape(boxTransform(b), wall_shapes.back().get());
    }
    // Adding children one by one leaves an unbalanced tree; rebuild it once for the lidar's ray walks.
    walls_shape->getDynamicAabbTree()->optimizeTopDown();
    btRigidBody::btRigidBodyConstructionInfo info(0.0, nullptr, walls_shape.get());  // at the identity
    info.m_friction = 0.0;
    info.m_restitution = 0.0;
    walls = std::make_unique<btRigidBody>(info);
    world->addRigidBody(walls.get(), kStaticGroup, kRobotGroup | kRayGroup);
  }

  void addObstacles()
  {
    for (const auto& b : spec.obstacles)
    {
      validateObstacle(b, spec.source);
      auto box = makeBox(b);
      addStatic(*box);
      obstacles[b.name] = std::move(box);
    }
  }

  void addRobot()
  {
    const RobotConfig& rc = config.robot;
    robot_shape = std::make_unique<RobotCylinder>(btVector3(rc.radius, rc.radius, 0.5 * rc.height));
    robot_shape->setMargin(kMaxMargin);
    btVector3 inertia(0, 0, 0);
    robot_shape->calculateLocalInertia(rc.mass, inertia);
    btRigidBody::btRigidBodyConstructionInfo info(rc.mass, nullptr, robot_shape.get(), inertia);
    info.m_startWorldTransform = robotTransform(spec.robot);
    info.m_friction = 0.0;  // the drive sets the velocity; friction would only add spin at a wall
    info.m_restitution = 0.0;
    robot = std::make_unique<btRigidBody>(info);
    robot->setLinearFactor(btVector3(1, 1, 0));
    // Contacts may push the robot (it slides along a wall) but never spin it: the wheels' grip sets the yaw
    // rate. With a zero angular factor the solver cannot change the angular velocity the drive sets.
    robot->setAngularFactor(btVector3(0, 0, 0));
    robot->setActivationState(DISABLE_DEACTIVATION);
    world->addRigidBody(robot.get(), kRobotGroup, kStaticGroup);
  }

  // Deepest penetration of the robot, at its current transform, into static geometry.
  double robotClearance()
  {
    robot->setInterpolationWorldTransform(robot->getWorldTransform());
    DeepestContact cb;
    world->contactTest(robot.get(), cb);
    return cb.min_distance;
  }

  void updateContacts()
  {
    // Closest gap to every object (and every wall of the compound) the robot has a contact manifold with.
    std::map<Touch, double> gap;
    const int n = dispatcher->getNumManifolds();
    for (int i = 0; i < n; ++i)
    {
      const btPersistentManifold* m = dispatcher->getManifoldByIndexInternal(i);
      const btCollisionObject* other = nullptr;
      if (m->getBody0() == robot.get())
        other = m->getBody1();
      else if (m->getBody1() == robot.get())
        other = m->getBody0();
      if (other == nullptr)
        continue;
      const bool robot_first = m->getBody0() == robot.get();
      for (int j = 0; j < m->getNumContacts(); ++j)
      {
        const btManifoldPoint& cp = m->getContactPoint(j);
        const double d = cp.getDistance();
        // The compound marks each point with the child it belongs to, on the compound's side.
        const Touch key{other, other == walls.get() ? (robot_first ? cp.m_index1 : cp.m_index0) : -1};
        auto it = gap.find(key);
        if (it == gap.end())
          gap.emplace(key, d);
        else
          it->second = std::min(it->second, d);
      }
    }
    for (auto it = touching.begin(); it != touching.end();)
    {
      auto g = gap.find(*it);
      if (g == gap.end() || g->second > config.contact.end_distance)
        it = touching.erase(it);
      else
        ++it;
    }
    for (const auto& [object, d] : gap)
      if (d <= config.contact.begin_distance && touching.insert(object).second)
        ++contacts;
  }
};

World::World(const WorldSpec& spec, const WorldConfig& config) : impl_(std::make_unique<Impl>())
{
  Impl& w = *impl_;
  w.spec = spec;
  w.config = config;
  validateConfig(config);
  // Two independent streams, so turning lidar noise on does not change the trajectory.
  w.wheel_rng.reseed(config.seed * 2 + 1);
  w.lidar_rng.reseed(config.seed * 2 + 2);

  w.makeBulletWorld();
  w.addWalls();
  w.addObstacles();
  w.addRobot();

  const double clearance = w.robotClearance();
  if (clearance < -kOverlapTolerance)
    throw WorldError((spec.source.empty() ? std::string("world") : spec.source) + ": robot spawn pose (" +
                     std::to_string(spec.robot.x) + ", " + std::to_string(spec.robot.y) +
                     ") overlaps a wall or an obstacle");
}

World::~World() = default;

CommandResult World::setCommand(double linear, double angular)
{
  return clampCommand(impl_->config.robot.drive, {linear, angular}, impl_->command);
}

BodyVelocity World::command() const
{
  return impl_->command;
}

void World::stop()
{
  impl_->command = BodyVelocity();
}

void World::step(double dt)
{
  if (!std::isfinite(dt) || dt <= 0.0)
    throw ArgumentError("World::step: dt must be finite and > 0, got " + std::to_string(dt));
  Impl& w = *impl_;
  const DiffDriveLimits& limits = w.config.robot.drive;
  w.drive = rampVelocity(limits, w.drive, w.command, dt);
  BodyVelocity executed = w.drive;
  if (w.config.robot.wheel_noise > 0.0)
  {
    WheelSpeeds wheels = toWheels(limits, w.drive);
    wheels.left *= 1.0 + w.config.robot.wheel_noise * w.wheel_rng.normal();
    wheels.right *= 1.0 + w.config.robot.wheel_noise * w.wheel_rng.normal();
    executed = fromWheels(limits, wheels);
  }
  const double yaw = yawOf(w.robot->getWorldTransform());
  w.robot->setLinearVelocity(btVector3(executed.linear * std::cos(yaw), executed.linear * std::sin(yaw), 0));
  w.robot->setAngularVelocity(btVector3(0, 0, executed.angular));
  // One fixed step of exactly dt, no sub-stepping or interpolation: this is what makes runs repeatable.
  w.world->stepSimulation(static_cast<btScalar>(dt), 0, static_cast<btScalar>(dt));
  w.updateContacts();
  w.time_ns += static_cast<int64_t>(std::llround(dt * 1e9));
  ++w.steps;
}

double World::time() const
{
  return static_cast<double>(impl_->time_ns) * 1e-9;
}

int64_t World::timeNanoseconds() const
{
  return impl_->time_ns;
}

uint64_t World::steps() const
{
  return impl_->steps;
}

RobotState World::robot() const
{
  const Impl& w = *impl_;
  RobotState s;
  s.pose = w.pose();
  const btVector3 v = w.robot->getLinearVelocity();
  s.velocity.linear = v.x() * std::cos(s.pose.yaw) + v.y() * std::sin(s.pose.yaw);
  s.velocity.angular = w.robot->getAngularVelocity().z();
  return s;
}

BodyVelocity World::driveVelocity() const
{
  return impl_->drive;
}

void World::scan(std::vector<float>& ranges)
{
  Impl& w = *impl_;
  castLidar(w.config.lidar, w.pose(), *w.broadphase, w.ray_stack, w.lidar_rng, ranges);
}

uint32_t World::contactCount() const
{
  return impl_->contacts;
}

bool World::inContact() const
{
  return !impl_->touching.empty();
}

bool World::addObstacle(const BoxSpec& box)
{
  Impl& w = *impl_;
  validateObstacle(box, "add obstacle");
  auto fresh = w.makeBox(box);
  DeepestContact cb;
  w.world->contactPairTest(w.robot.get(), fresh->body.get(), cb);
  if (cb.min_distance < -kOverlapTolerance)
    throw WorldError("add obstacle: '" + box.name + "' would overlap the robot");
  bool replaced = false;
  auto it = w.obstacles.find(box.name);
  if (it != w.obstacles.end())
  {
    w.removeStatic(*it->second);
    w.obstacles.erase(it);
    replaced = true;
  }
  w.addStatic(*fresh);
  w.obstacles[box.name] = std::move(fresh);
  return replaced;
}

bool World::removeObstacle(const std::string& name)
{
  Impl& w = *impl_;
  auto it = w.obstacles.find(name);
  if (it == w.obstacles.end())
    return false;
  w.removeStatic(*it->second);
  w.obstacles.erase(it);
  return true;
}

std::vector<std::string> World::obstacleNames() const
{
  std::vector<std::string> names;
  for (const auto& kv : impl_->obstacles)
    names.push_back(kv.first);
  return names;
}

void World::resetRobot(const Pose2D& pose)
{
  Impl& w = *impl_;
  validatePose(pose, "reset pose");  // a pose Bullet's single precision can hold (world_file.h)
  const btTransform old = w.robot->getWorldTransform();
  w.robot->setWorldTransform(w.robotTransform(pose));
  if (w.robotClearance() < -kOverlapTolerance)
  {
    w.robot->setWorldTransform(old);
    w.robot->setInterpolationWorldTransform(old);
    throw WorldError("reset pose: (" + std::to_string(pose.x) + ", " + std::to_string(pose.y) +
                     ") overlaps a wall or an obstacle");
  }
  w.robot->setLinearVelocity(btVector3(0, 0, 0));
  w.robot->setAngularVelocity(btVector3(0, 0, 0));
  w.robot->clearForces();
  w.command = BodyVelocity();
  w.drive = BodyVelocity();
  // Old manifolds describe the old pose; drop them so a teleport neither counts nor hides a contact.
  w.world->getBroadphase()->getOverlappingPairCache()->cleanProxyFromPairs(w.robot->getBroadphaseHandle(),
                                                                           w.dispatcher.get());
  w.world->updateSingleAabb(w.robot.get());
  w.touching.clear();
}

std::vector<BoxSpec> World::obstacles() const
{
  std::vector<BoxSpec> boxes;
  for (const auto& kv : impl_->obstacles)
    boxes.push_back(kv.second->spec);
  return boxes;
}

const WorldSpec& World::spec() const
{
  return impl_->spec;
}

const WorldConfig& World::config() const
{
  return impl_->config;
}
}  // namespace sim
}  // namespace lifelong_nav

// engine/world.cpp stands in for Box2D's step timers (b2Timer), which read the clock about twenty
// times a step for a profile the project never reads. The stand-ins must be the ones Box2D's own
// calls reach: a step that takes a measurable time then reports a profile of zeros.
#include <box2d/box2d.h>
#include <gtest/gtest.h>

#include <chrono>

#include "engine/world.hpp"
#include "engine/scene.hpp"

namespace bc {
namespace {

TEST(Box2DTimers, ASlowWorldStepReportsAZeroProfileSoItReadNoClock) {
  // A program with a World links engine/world.cpp's definitions; this one builds one to be sure.
  World world(paper_scene(), 1);
  (void)world;

  // 400 circles dropped into a box: a step of well over 50 us.
  b2World w(b2Vec2(0.0f, -10.0f));
  b2BodyDef ground_def;
  b2Body* ground = w.CreateBody(&ground_def);
  b2EdgeShape edge;
  edge.SetTwoSided(b2Vec2(-10.0f, 0.0f), b2Vec2(10.0f, 0.0f));
  ground->CreateFixture(&edge, 0.0f);
  b2CircleShape circle;
  circle.m_radius = 0.25f;
  for (int i = 0; i < 400; ++i) {
    b2BodyDef def;
    def.type = b2_dynamicBody;
    def.position.Set(-5.0f + 0.5f * static_cast<float>(i % 20), 0.3f + 0.5f * static_cast<float>(i / 20));
    w.CreateBody(&def)->CreateFixture(&circle, 1.0f);
  }
  double slowest_us = 0.0;
  for (int k = 0; k < 60; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    w.Step(1.0f / 60.0f, 8, 3);
    const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
    if (us > slowest_us) slowest_us = us;
  }
  ASSERT_GT(slowest_us, 50.0) << "the step is too quick to tell the timers apart";
  // Box2D's own timers would report the last step's time, its collide and solve phases.
  const b2Profile& p = w.GetProfile();
  EXPECT_EQ(p.step, 0.0f);
  EXPECT_EQ(p.collide, 0.0f);
  EXPECT_EQ(p.solve, 0.0f);
  EXPECT_EQ(p.broadphase, 0.0f);
}

}  // namespace
}  // namespace bc

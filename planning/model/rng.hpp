#pragma once
// Seeded random streams, reproducible bit for bit on any platform: xoshiro256** seeded through
// splitmix64, with our own uniform and normal samplers (std::normal_distribution is not specified
// bit for bit across standard libraries).
#include <cstdint>

namespace bc {

// One stream per purpose, so that e.g. changing the particle count leaves the balloon's path alone.
enum class Stream : std::uint64_t {
  kStart = 1,        // the balloon's random start state
  kObservation = 2,  // observation noise
  kTurbulence = 3,   // the true balloon's velocity kicks
  kPhiTold = 4,      // the noise on the phi the robot is told
  kParticles = 5,    // the goal predictor's particles
  kDropout = 6,      // which ticks' observations are missing (observation.dropout)
};

class Rng {
 public:
  // The stream for (seed, purpose): different purposes give independent sequences.
  Rng(std::uint64_t seed, Stream stream);
  // Draw `draw` of that stream: another independent sequence for the same (seed, purpose), for a
  // what-if of the same episode under other noise. Draw 0 is Rng(seed, stream) itself.
  Rng(std::uint64_t seed, Stream stream, std::uint64_t draw);
  explicit Rng(std::uint64_t seed);

  std::uint64_t next();
  // Uniform in [0, 1) with 53 random bits.
  double uniform();
  // Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Standard normal by the Marsaglia polar method; the spare value is kept for the next call.
  double normal();
  double normal(double mean, double stddev) { return mean + stddev * normal(); }

 private:
  std::uint64_t s_[4];
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace bc

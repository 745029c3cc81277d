#include "identune/design/genetic_algorithm.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <thread>
#include <unordered_map>

#include "identune/analysis/error.h"
#include "identune/analysis/random.h"
#include "worker_pool.h"

namespace identune::design {
namespace {

using Genome = std::vector<std::uint32_t>;  // one Gray-coded word per variable

struct GenomeHash {
  std::size_t operator()(const Genome& g) const {
    std::uint64_t h = 0xcbf29ce484222325ULL;
    for (const std::uint32_t w : g) h = (h ^ w) * 0x100000001b3ULL;
    return static_cast<std::size_t>(h);
  }
};

std::uint32_t FromGray(std::uint32_t g) {
  for (std::uint32_t shift = 1; shift < 32; shift <<= 1) g ^= g >> shift;
  return g;
}

std::size_t Below(analysis::Random& random, std::size_t n) {
  return std::min(n - 1, static_cast<std::size_t>(random.Uniform() * static_cast<double>(n)));
}

// Linear-ranking fitness of each individual (higher is fitter), tied costs averaged.
std::vector<double> RankFitness(const std::vector<double>& costs, double pressure) {
  const std::size_t n = costs.size();
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  // Worst first: descending cost.
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return costs[a] > costs[b]; });
  std::vector<double> fitness(n);
  for (std::size_t start = 0; start < n;) {
    std::size_t end = start + 1;
    while (end < n && costs[order[end]] == costs[order[start]]) ++end;
    double sum = 0.0;
    for (std::size_t i = start; i < end; ++i) {
      sum += 2.0 - pressure +
             2.0 * (pressure - 1.0) * static_cast<double>(i) / static_cast<double>(n - 1);
    }
    for (std::size_t i = start; i < end; ++i) {
      fitness[order[i]] = sum / static_cast<double>(end - start);
    }
    start = end;
  }
  return fitness;
}

// Stochastic universal sampling: `count` picks with equally spaced pointers.
std::vector<std::size_t> SelectUniversal(const std::vector<double>& fitness, std::size_t count,
                                         analysis::Random& random) {
  const double total = std::accumulate(fitness.begin(), fitness.end(), 0.0);
  std::vector<std::size_t> picks;
  picks.reserve(count);
  const double spacing = total / static_cast<double>(count);
  double pointer = random.Uniform() * spacing;
  double cumulative = 0.0;
  std::size_t i = 0;
  for (std::size_t k = 0; k < count; ++k) {
    while (i + 1 < fitness.size() && cumulative + fitness[i] <= pointer) cumulative += fitness[i++];
    picks.push_back(i);
    pointer += spacing;
  }
  for (std::size_t k = count; k > 1; --k) std::swap(picks[k - 1], picks[Below(random, k)]);
  return picks;
}

// Swaps every bit after position `point` (bits numbered from each variable's most
// significant, variable by variable) between a and b.
void CrossOver(Genome& a, Genome& b, int bits, int point) {
  for (std::size_t v = 0; v < a.size(); ++v) {
    const int first = static_cast<int>(v) * bits;
    if (point >= first + bits) continue;
    const int keep = std::max(0, point - first);  // leading bits that stay
    const std::uint32_t mask = (1u << (bits - keep)) - 1u;
    const std::uint32_t swap = (a[v] ^ b[v]) & mask;
    a[v] ^= swap;
    b[v] ^= swap;
  }
}

}  // namespace

bool GeneticOptions::IsValid(std::string* why) const {
  auto fail = [&](std::string message) {
    if (why != nullptr) *why = std::move(message);
    return false;
  };
  if (population < 2) return fail(fmt::format("population {} is below 2", population));
  if (generations < 0) return fail(fmt::format("generations {} is negative", generations));
  if (!(crossover >= 0.0 && crossover <= 1.0)) {
    return fail(fmt::format("crossover rate {} is not in [0, 1]", crossover));
  }
  if (!(mutation >= 0.0 && mutation <= 1.0)) {
    return fail(fmt::format("mutation rate {} is not in [0, 1]", mutation));
  }
  if (!(selective_pressure >= 1.0 && selective_pressure <= 2.0)) {
    return fail(fmt::format("selective pressure {} is not in [1, 2]", selective_pressure));
  }
  if (bits < 2 || bits > 31) return fail(fmt::format("bits per variable {} is not in 2..31", bits));
  if (elite < 0 || elite >= population) {
    return fail(fmt::format("elite {} is not in 0..population-1", elite));
  }
  if (threads < 0) return fail(fmt::format("threads {} is negative", threads));
  return true;
}

int ResolveThreads(int threads) {
  if (threads > 0) return threads;
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

GeneticResult MinimizeGenetic(std::span<const double> lower, std::span<const double> upper,
                              const GeneticCost& cost, const GeneticOptions& options,
                              const GeneticProgress& progress) {
  ThrowIfInvalid(options);
  if (lower.empty() || lower.size() != upper.size()) {
    throw InvalidInput("bounds need the same number (>= 1) of lower and upper values");
  }
  for (std::size_t v = 0; v < lower.size(); ++v) {
    if (!std::isfinite(lower[v]) || !std::isfinite(upper[v]) || !(lower[v] < upper[v])) {
      throw InvalidInput(fmt::format("variable {}: bounds [{}, {}] are not finite and increasing",
                                     v, lower[v], upper[v]));
    }
  }
  const std::size_t variables = lower.size();
  const std::size_t n = static_cast<std::size_t>(options.population);
  const int bits = options.bits;
  const std::uint32_t word_mask = (1u << bits) - 1u;
  const double levels = std::ldexp(1.0, bits);
  auto decode = [&](const Genome& g) {
    std::vector<double> x(variables);
    for (std::size_t v = 0; v < variables; ++v) {
      x[v] =
          lower[v] + (upper[v] - lower[v]) * (static_cast<double>(FromGray(g[v])) + 0.5) / levels;
    }
    return x;
  };

  detail::WorkerPool pool(ResolveThreads(options.threads));
  std::unordered_map<Genome, double, GenomeHash> cache;
  GeneticResult result;
  auto evaluate = [&](const std::vector<Genome>& genomes) {
    std::vector<const Genome*> fresh;
    for (const Genome& g : genomes) {
      if (cache.emplace(g, 0.0).second) fresh.push_back(&cache.find(g)->first);
    }
    std::vector<double> values(fresh.size());
    pool.ParallelFor(fresh.size(), [&](std::size_t i, int worker) {
      const std::vector<double> x = decode(*fresh[i]);
      const double c = cost(x, worker);
      values[i] = std::isnan(c) ? HUGE_VAL : c;
    });
    for (std::size_t i = 0; i < fresh.size(); ++i) cache[*fresh[i]] = values[i];
    result.evaluations += fresh.size();
    std::vector<double> costs(genomes.size());
    for (std::size_t i = 0; i < genomes.size(); ++i) costs[i] = cache.at(genomes[i]);
    return costs;
  };

  analysis::Random random(options.seed);
  std::vector<Genome> population(n, Genome(variables));
  for (Genome& g : population) {
    for (std::uint32_t& w : g) w = static_cast<std::uint32_t>(random.Next() >> 32) & word_mask;
  }
  std::vector<double> costs = evaluate(population);
  auto record = [&](int generation) {
    result.history.push_back(*std::min_element(costs.begin(), costs.end()));
    if (progress) progress(generation, result.history.back());
  };
  record(0);

  const std::size_t elite = static_cast<std::size_t>(options.elite);
  const int total_bits = static_cast<int>(variables) * bits;
  for (int generation = 1; generation <= options.generations; ++generation) {
    const std::vector<double> fitness = RankFitness(costs, options.selective_pressure);
    const std::vector<std::size_t> parents = SelectUniversal(fitness, n - elite, random);
    std::vector<Genome> next;
    next.reserve(n);
    for (const std::size_t p : parents) next.push_back(population[p]);
    for (std::size_t k = 0; k + 1 < next.size(); k += 2) {
      if (random.Uniform() < options.crossover && total_bits > 1) {
        const int point =
            1 + static_cast<int>(Below(random, static_cast<std::size_t>(total_bits - 1)));
        CrossOver(next[k], next[k + 1], bits, point);
      }
    }
    for (Genome& g : next) {
      for (std::uint32_t& w : g) {
        for (int b = 0; b < bits; ++b) {
          if (random.Uniform() < options.mutation) w ^= 1u << b;
        }
      }
    }
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return costs[a] < costs[b]; });
    for (std::size_t e = 0; e < elite; ++e) next.push_back(population[order[e]]);
    population = std::move(next);
    costs = evaluate(population);
    record(generation);
  }

  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return costs[a] < costs[b]; });
  for (const std::size_t i : order) {
    result.final_population.push_back(decode(population[i]));
    result.final_costs.push_back(costs[i]);
  }
  result.best = result.final_population.front();
  result.best_cost = result.final_costs.front();
  if (std::isfinite(result.best_cost)) {
    result.termination = GeneticTermination::kMaxGenerations;
    result.message = fmt::format("{} generations, {} evaluations: best cost {}",
                                 options.generations, result.evaluations, result.best_cost);
  } else {
    result.termination = GeneticTermination::kNoFeasiblePoint;
    result.message = fmt::format("{} generations, {} evaluations: no point of finite cost",
                                 options.generations, result.evaluations);
  }
  return result;
}

}  // namespace identune::design

#include "geometry/wire_scaffold/refinement_loop.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <tuple>
#include <utility>

#include "core/input_error.hpp"
#include "geometry/wire_scaffold/refinement.hpp"

namespace zipfab::geometry::wire_scaffold {

namespace {

// Added members never soften a frame and a collinear split is exact (Euler–Bernoulli elements
// carry end loads exactly), so a compliance above the old one by more than round-off is a
// defect in the candidate, not a trade-off.
constexpr double kComplianceTolerance = 1e-9;
constexpr double kStressTieQuantum_MPa = 1e-6;

int max_stress_node(const FrameSolution& solution) {
  const auto& S = solution.node_stress_MPa;
  return static_cast<int>(std::max_element(S.begin(), S.end()) - S.begin());
}

double max_stress_MPa(const FrameSolution& solution) {
  const auto& S = solution.node_stress_MPa;
  return S.empty() ? 0 : *std::max_element(S.begin(), S.end());
}

double average_stress_MPa(const FrameSolution& solution) {
  const auto& S = solution.node_stress_MPa;
  return S.empty() ? 0 : std::accumulate(S.begin(), S.end(), 0.0) / static_cast<double>(S.size());
}

void check_arguments(double yield_MPa, int max_iterations, const std::string& where) {
  if (!(std::isfinite(yield_MPa) && yield_MPa > 0))
    throw InputError(
        fmt::format("{}: the yield stress must be positive, got {} MPa", where, yield_MPa));
  if (max_iterations < 0)
    throw InputError(fmt::format("{}: the refinement iteration limit must be 0 or more, got {}",
                                 where, max_iterations));
}

// A candidate solved in full. This is spec 001's "ssa: false" reference: subsection analysis
// (solving only the region around the triangle) is left out, as a full solve of a scaffold of a
// few hundred nodes takes milliseconds.
struct Evaluated {
  CandidateResult result;
  const Candidate* candidate = nullptr;
  FrameSolution solution;
};

Evaluated evaluate(const Candidate& candidate, double compliance_before_Nmm,
                   const std::string& where) {
  Evaluated evaluated{{}, &candidate, FrameSolver::solve(candidate.model, where)};
  CandidateResult& r = evaluated.result;
  r.type = candidate.type;
  r.i = candidate.i;
  r.j = candidate.j;
  r.k = candidate.k;
  r.average_stress_MPa = average_stress_MPa(evaluated.solution);
  r.max_stress_MPa = max_stress_MPa(evaluated.solution);
  r.added_length_mm = candidate.added_length_mm;
  r.compliance_Nmm = evaluated.solution.compliance_Nmm;
  r.raises_compliance =
      r.compliance_Nmm >
      compliance_before_Nmm + kComplianceTolerance * std::abs(compliance_before_Nmm);
  return evaluated;
}

auto rank_key(const CandidateResult& r, RankBy rank) {
  const auto quantised = [](double stress) { return std::llround(stress / kStressTieQuantum_MPa); };
  return std::make_tuple(rank == RankBy::max_stress ? quantised(r.max_stress_MPa) : 0,
                         quantised(r.average_stress_MPa), r.added_length_mm, r.type, r.i, r.j, r.k);
}

struct Current {
  FrameModel model;
  FrameSolution solution;
};

// A step at `node` begins with the figures before it, which stand after it too until a candidate
// is accepted.
void begin_step(const Current& current, int node, RefinementStep& record) {
  record.node = node;
  record.max_stress_before_MPa = max_stress_MPa(current.solution);
  record.compliance_before_Nmm = current.solution.compliance_Nmm;
  record.max_stress_after_MPa = record.max_stress_before_MPa;
  record.compliance_after_Nmm = record.compliance_before_Nmm;
}

// The model and solution move on to the accepted candidate.
void accept(Current& current, Evaluated& chosen, RefinementStep& record) {
  record.max_stress_after_MPa = chosen.result.max_stress_MPa;
  record.compliance_after_Nmm = chosen.result.compliance_Nmm;
  current.model = chosen.candidate->model;
  current.solution = std::move(chosen.solution);
}

// One step at the highest-stress node; the model and solution move on when a candidate is
// accepted. Returns whether one was.
bool step(Current& current, const ScaffoldRules& rules, RankBy rank, const std::string& where,
          RefinementStep& record) {
  begin_step(current, max_stress_node(current.solution), record);
  const std::vector<Candidate> candidates =
      candidates_at(current.model, current.solution, record.node, rules);
  std::vector<Evaluated> evaluated;
  for (const Candidate& candidate : candidates)
    evaluated.push_back(evaluate(candidate, record.compliance_before_Nmm, where));
  std::stable_sort(evaluated.begin(), evaluated.end(),
                   [rank](const Evaluated& a, const Evaluated& b) {
                     return rank_key(a.result, rank) < rank_key(b.result, rank);
                   });
  for (const Evaluated& e : evaluated) record.candidates.push_back(e.result);
  record.chosen = first_acceptable(record.candidates);
  record.compliance_rejections =
      record.chosen >= 0 ? record.chosen : static_cast<int>(record.candidates.size());
  if (record.chosen < 0) return false;
  accept(current, evaluated[record.chosen], record);
  return true;
}

// A refinement the design names, applied as a step with it as the one candidate.
void apply_named(Current& current, const NamedRefinement& named, const ScaffoldRules& rules,
                 const std::string& where, RefinementStep& record) {
  const int count = static_cast<int>(current.model.nodes_mm.size());
  for (int node : {named.i, named.j, named.k})
    if (node < 0 || node >= count)
      throw InputError(fmt::format("{}: node {} does not exist (the scaffold has {} nodes here)",
                                   named.where, node, count));
  const auto candidate = make_candidate(current.model, current.solution.node_stress_MPa, named.type,
                                        named.i, named.j, named.k);
  if (!candidate)
    throw InputError(fmt::format(
        "{}: type {} of triangle ({}, {}, {}) needs rods {}–{} and {}–{} "
        "not on one line",
        named.where, named.type, named.i, named.j, named.k, named.i, named.j, named.i, named.k));
  require_rules(candidate->model, rules, named.where);
  const FrameModel& m = candidate->model;
  if (const auto clashes =
          rod_clashes(m.nodes_mm, m.rods, m.section.diameter_mm, candidate->first_link_rod);
      !clashes.empty())
    throw InputError(fmt::format("{}: {}", named.where, clashes.front().what));
  begin_step(current, named.i, record);
  Evaluated chosen = evaluate(*candidate, record.compliance_before_Nmm, where);
  record.candidates = {chosen.result};
  record.chosen = 0;
  accept(current, chosen, record);
}

}  // namespace

const char* to_string(StopReason reason) {
  switch (reason) {
    case StopReason::below_yield:
      return "below yield";
    case StopReason::no_candidate_keeps_rules:
      return "no candidate keeps the rules";
    case StopReason::iteration_limit:
      return "iteration limit";
  }
  return "?";
}

const char* to_string(RankBy rank) {
  return rank == RankBy::max_stress ? "max_stress" : "average_stress";
}

void rank_candidates(std::vector<CandidateResult>& candidates, RankBy rank) {
  std::stable_sort(candidates.begin(), candidates.end(),
                   [rank](const CandidateResult& a, const CandidateResult& b) {
                     return rank_key(a, rank) < rank_key(b, rank);
                   });
}

int first_acceptable(const std::vector<CandidateResult>& ranked) {
  for (std::size_t n = 0; n < ranked.size(); ++n)
    if (!ranked[n].raises_compliance) return static_cast<int>(n);
  return -1;
}

RefinementReport refine(FrameModel model, double yield_MPa, const ScaffoldRules& rules,
                        int max_iterations, const std::string& where, RankBy rank) {
  return refine(std::move(model), yield_MPa, rules, max_iterations, where, rank, {});
}

RefinementReport refine(FrameModel model, double yield_MPa, const ScaffoldRules& rules,
                        int max_iterations, const std::string& where, RankBy rank,
                        const std::vector<NamedRefinement>& named) {
  check_arguments(yield_MPa, max_iterations, where);
  require_rules(model, rules, where);
  Current current{std::move(model), {}};
  current.solution = FrameSolver::solve(current.model, where);
  RefinementReport report;
  report.rank = rank;
  report.max_stress_before_MPa = max_stress_MPa(current.solution);
  report.stop = StopReason::below_yield;
  for (const NamedRefinement& refinement : named)
    apply_named(current, refinement, rules, where, report.steps.emplace_back());
  const std::size_t named_steps = report.steps.size();
  while (max_stress_MPa(current.solution) > yield_MPa) {
    if (static_cast<int>(report.steps.size() - named_steps) >= max_iterations) {
      report.stop = StopReason::iteration_limit;
      break;
    }
    RefinementStep& record = report.steps.emplace_back();
    const bool accepted = step(current, rules, rank, where, record);
    report.compliance_rejections += record.compliance_rejections;
    if (!accepted) {
      // Every candidate broke the rules (or, against the theory, raised the compliance).
      report.stop = StopReason::no_candidate_keeps_rules;
      report.stuck_node = record.node;
      break;
    }
  }
  report.max_stress_after_MPa = max_stress_MPa(current.solution);
  report.model = std::move(current.model);
  report.solution = std::move(current.solution);
  return report;
}

}  // namespace zipfab::geometry::wire_scaffold

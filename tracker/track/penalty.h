#pragma once
// The tracker's cost (thesis section 3.2.3): ε(p) = ‖e‖₂ / N_e + K(α) (eq. 3.9), with
// the penalty of statistically improbable articulatory parameters K(α) = Σ ρ(α_i),
// ρ(x) = λ (exp((|x| − γ)²) − 1) if |x| ≥ γ, else 0 (eq. 3.10).
//
// ‖e‖₂ is the Euclidean norm itself, not its square: the thesis writes ‖e‖₂ and states "où ‖ ‖₂
// désigne la norme euclidienne de R^{N_e}" (the only squared norm in chapter 3 is the
// least-squares form ‖r(p)‖²₂ it quotes for Levenberg-Marquardt, footnote 29).

#include <Eigen/Core>
#include <cstdint>

namespace plavis::tracker {

/// λ and γ of eq. 3.10; the thesis's defaults (section 3.2.3: "par défaut le système utilise
/// λ = 1/5 et γ = 3"; α is in units of σ, so |α| ≥ 3 is beyond 3σ).
struct PenaltyOptions {
  double lambda = 0.2;
  double gamma = 3.0;
  /// Throws core::InputError naming 'lambda' or 'gamma' unless each is finite and ≥ 0
  /// (the thesis asks for positive values; λ = 0 turns the penalty off).
  void Check() const;
};

/// ρ(x) of eq. 3.10. C¹: ρ(γ) = ρ'(γ) = 0. +∞ when exp overflows (|x| − γ > about 26.6).
double PenaltyTerm(double x, const PenaltyOptions& options = {});

/// K(α) = Σ ρ(α_i) (eq. 3.10) over `count` parameters.
double Penalty(const double* alpha, int count, const PenaltyOptions& options = {});
double Penalty(const Eigen::Ref<const Eigen::VectorXd>& alpha, const PenaltyOptions& options = {});

/// ε = sqrt(squared_norm) / count + K(α) (eq. 3.9), for residuals accumulated without being
/// stored (the texture residual's support S(p) changes with p: eq. 3.3-3.4). An empty residual
/// (count = 0: nothing of the face is visible) gives +∞, which the optimiser never accepts.
double TrackingCost(double squared_norm, std::int64_t count, const double* alpha, int alpha_count,
                    const PenaltyOptions& options = {});

/// ε(p) = ‖e‖₂ / N_e + K(α) (eq. 3.9) of a residual vector e (N_e = e.size()).
double TrackingCost(const Eigen::Ref<const Eigen::VectorXd>& residual,
                    const Eigen::Ref<const Eigen::VectorXd>& alpha,
                    const PenaltyOptions& options = {});

}  // namespace plavis::tracker

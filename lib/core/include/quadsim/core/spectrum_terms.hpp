// The spectrum terms of the twelve signals (SPEC §12.2), a block of steps at a
// time by a chirp-z transform (exogenous.hpp explains the method). T is double
// for one scenario, or a lane type (simd.hpp) for a batch: its terms are the
// same in number, order and component count in every lane (batch_key has each
// signal's component counts), each lane its own realisation, so its own band,
// amplitudes, phases and tables. Every operation on a T is lane by lane, and a
// batch copies each lane's tables from its single run: so lane k of a batch
// computes exactly what its single run computes.
#pragma once

#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstring>
#include <stdexcept>
#include <type_traits>
#include <vector>

#include "quadsim/core/controller.hpp"
#include "quadsim/core/simd.hpp"
#include "quadsim/core/sincos.hpp"
#include "quadsim/core/types.hpp"

namespace quadsim {

namespace spectrum_kernel {

/// The transform length of a term of n components: L >= 2 n, so that a block
/// has at least n / 2 steps (n + 2 B - 1 <= L), and at least 64. L >= 4 n
/// measured faster (dryden_helix: 1074 M instructions a run against 1291 M)
/// but its chirps' angles d m^2 / 2 reach 4 pi n in the widest band, whose
/// rounding made the error 1.35e-11 of the rms against 3.1e-12 (the direct
/// w_k t + p_k's own) with 2 n (tests/test_signal.cpp).
[[nodiscard]] inline std::size_t transform_length(std::size_t n) {
  return std::bit_ceil(std::max<std::size_t>(2 * n, 64));
}

/// One stage of an in-place radix-2 FFT of length L: butterfly(a, b, w) on the
/// pairs (x_{s + j}, x_{s + j + half}) of every group s, w = e^{-2 pi i j / (2 half)}
/// = `twiddle_*`[j] (the stage's own table, so that j reads it in order). With
/// kWidth > 1 (T double, half a multiple of kWidth) kWidth pairs at a time as
/// vectors: the same operations pair by pair.
template <std::size_t kWidth, class T, class Butterfly>
[[gnu::always_inline]] inline void fft_stage(T* __restrict re, T* __restrict im,
                                             std::size_t length, std::size_t half,
                                             const double* __restrict twiddle_re,
                                             const double* __restrict twiddle_im,
                                             Butterfly&& butterfly) {
  using V = std::conditional_t<kWidth == 1, T, simd::Lanes<kWidth>>;
  const auto load = [](const auto* p) {
    V v;
    std::memcpy(&v, p, sizeof v);
    return v;
  };
  const auto load_twiddle = [](const double* p) {
    if constexpr (kWidth == 1) {
      return *p;
    } else {
      V v;
      std::memcpy(&v, p, sizeof v);
      return v;
    }
  };
  for (std::size_t start = 0; start < length; start += 2 * half) {
    T* const re_a = re + start;
    T* const im_a = im + start;
    for (std::size_t j = 0; j < half; j += kWidth) {
      V ar = load(re_a + j), ai = load(im_a + j), br = load(re_a + j + half),
        bi = load(im_a + j + half);
      butterfly(ar, ai, br, bi, load_twiddle(twiddle_re + j), load_twiddle(twiddle_im + j));
      std::memcpy(re_a + j, &ar, sizeof ar);
      std::memcpy(im_a + j, &ai, sizeof ai);
      std::memcpy(re_a + j + half, &br, sizeof br);
      std::memcpy(im_a + j + half, &bi, sizeof bi);
    }
  }
}

/// The stage's pairs kWidth at a time where half allows, else one at a time.
template <std::size_t kWidth, class T, class Butterfly>
[[gnu::always_inline]] inline void fft_stage_at(T* re, T* im, std::size_t length,
                                                std::size_t half, const double* twiddle_re,
                                                const double* twiddle_im, Butterfly&& butterfly) {
  if (kWidth > 1 && half % kWidth == 0) {
    fft_stage<kWidth>(re, im, length, half, twiddle_re + half - 1, twiddle_im + half - 1,
                      butterfly);
  } else {
    fft_stage<1>(re, im, length, half, twiddle_re + half - 1, twiddle_im + half - 1, butterfly);
  }
}

/// Decimation in frequency, x_m -> sum_n x_n e^{-2 pi i m n / L} in bit-reversed
/// order of m. `twiddle_*` hold each stage's table at [half - 1, 2 half - 1).
/// kWidth > 1 only for T = double.
template <std::size_t kWidth = 1, class T>
[[gnu::always_inline]] inline void forward_fft(T* re, T* im, std::size_t length,
                                               const double* twiddle_re,
                                               const double* twiddle_im) {
  for (std::size_t half = length / 2; half >= 1; half /= 2) {
    fft_stage_at<kWidth>(re, im, length, half, twiddle_re, twiddle_im,
                         [](auto& ar, auto& ai, auto& br, auto& bi, auto c, auto s) {
                           const auto dr = ar - br, di = ai - bi;
                           ar = ar + br;
                           ai = ai + bi;
                           br = dr * c - di * s;
                           bi = dr * s + di * c;
                         });
  }
}

/// The inverse of forward_fft times L: bit-reversed order in, natural order out
/// (decimation in time with the conjugate twiddles).
template <std::size_t kWidth = 1, class T>
[[gnu::always_inline]] inline void inverse_fft(T* re, T* im, std::size_t length,
                                               const double* twiddle_re,
                                               const double* twiddle_im) {
  for (std::size_t half = 1; half < length; half *= 2) {
    fft_stage_at<kWidth>(re, im, length, half, twiddle_re, twiddle_im,
                         [](auto& ar, auto& ai, auto& br, auto& bi, auto c, auto s) {
                           const auto turned_r = br * c + bi * s, turned_i = bi * c - br * s;
                           br = ar - turned_r;
                           bi = ai - turned_i;
                           ar = ar + turned_r;
                           ai = ai + turned_i;
                         });
  }
}

/// A block's convolution (SpectrumTermsOf::convolve): forward_fft, the
/// product with the transformed kernel `kernel_*`, inverse_fft, in place.
template <std::size_t kWidth = 1, class T>
[[gnu::always_inline]] inline void convolve(T* __restrict re, T* __restrict im,
                                            std::size_t length, const T* __restrict kernel_re,
                                            const T* __restrict kernel_im,
                                            const double* twiddle_re, const double* twiddle_im) {
  forward_fft<kWidth>(re, im, length, twiddle_re, twiddle_im);
  for (std::size_t m = 0; m < length; ++m) {
    const T r = re[m] * kernel_re[m] - im[m] * kernel_im[m];
    im[m] = re[m] * kernel_im[m] + im[m] * kernel_re[m];
    re[m] = r;
  }
  inverse_fft<kWidth>(re, im, length, twiddle_re, twiddle_im);
}

/// convolve over doubles (a single run), built for AVX2 and baseline x86-64,
/// the better one chosen at load time (exogenous.cpp).
void convolve_one(double* re, double* im, std::size_t length, const double* kernel_re,
                  const double* kernel_im, const double* twiddle_re, const double* twiddle_im);

/// Extends `re`, `im` to the twiddles forward_fft and inverse_fft take for
/// `length` (a power of 2): the stage of pairs `half` apart takes
/// e^{-2 pi i j / (2 half)}, j < half, at [half - 1, 2 half - 1). A stage's
/// table does not depend on the length, so one table, the longest transform's,
/// serves every shorter one as its first L - 1 entries. -2 pi j / (2 half)
/// rounds to the bits of -2 pi m / L at m = j L / (2 half) (the two differ by
/// a power of 2), so each length's twiddles are those of its own table
/// (tests/test_signal.cpp).
inline void extend_twiddles(std::size_t length, std::vector<double>& re,
                            std::vector<double>& im) {
  for (std::size_t half = re.size() + 1; half < length; half *= 2) {
    for (std::size_t j = 0; j < half; ++j) {
      const auto w = sin_cos(-6.283185307179586 * static_cast<double>(j) /
                             static_cast<double>(2 * half));
      re.push_back(w.cos);
      im.push_back(w.sin);
    }
  }
}

}  // namespace spectrum_kernel

/// Adds a term's value to signal `signal` of `out` (0..5 the references, with
/// its rate and acceleration; 6..11 the disturbances).
template <class T>
void add_to_signal(std::size_t signal, const T& value, const T& rate, const T& acceleration,
                   ExogenousOf<T>& out) {
  if (signal < kChannels) {
    out.reference[signal] += value;
    out.reference_rate[signal] += rate;
    out.reference_acceleration[signal] += acceleration;
  } else {
    out.disturbance[signal - kChannels] += value;
  }
}

template <class T>
class SpectrumTermsOf {
 public:
  explicit SpectrumTermsOf(double dt = 0.0) : dt_(dt) {}

  /// A term of `signal`: components w_k = w_lo + (k + 1/2) dw with amplitudes a_k
  /// and phases p_k (SPEC §12.2; omega holds the realised w_k).
  void add_term(std::size_t signal, double omega_lo, double d_omega,
                const std::vector<double>& omega, const std::vector<double>& amplitude,
                const std::vector<double>& phase)
    requires simd::kScalar<T>
  {
    Term term;
    term.signal = signal;
    term.begin = omega_.size();
    term.end = term.begin + omega.size();
    omega_.insert(omega_.end(), omega.begin(), omega.end());
    amplitude_.insert(amplitude_.end(), amplitude.begin(), amplitude.end());
    phase_.insert(phase_.end(), phase.begin(), phase.end());
    const std::size_t n = omega.size();
    const std::size_t length = spectrum_kernel::transform_length(n);
    term.block = static_cast<long long>((length - n + 1) / 2);
    const std::size_t outputs = 2 * static_cast<std::size_t>(term.block);
    // Output j is at t_0 + j h, h = dt / 2: the steps (j even) and the midpoints.
    // With d = dw h and k j = (k^2 + j^2 - (j - k)^2) / 2,
    //   sum_k C_k e^{i w_k j h} = post_j sum_k (C_k pre_k) kernel_{j - k},
    // pre_k = e^{i d k^2 / 2}, kernel_m = e^{-i d m^2 / 2},
    // post_j = e^{i ((w_lo + dw / 2) h j + d j^2 / 2)}: a convolution, by FFTs of length L.
    const double h = 0.5 * dt_;
    const double d = d_omega * h;
    const double theta = (omega_lo + 0.5 * d_omega) * h;
    const auto square = [](std::size_t m) { return static_cast<double>(m * m); };
    spectrum_kernel::extend_twiddles(length, twiddle_re_, twiddle_im_);
    for (std::size_t k = 0; k < n; ++k) {
      const auto w = sin_cos(0.5 * d * square(k));
      term.pre_re.push_back(w.cos);
      term.pre_im.push_back(w.sin);
    }
    for (std::size_t j = 0; j < outputs; ++j) {
      const auto w = sin_cos(theta * static_cast<double>(j) + 0.5 * d * square(j));
      term.post_re.push_back(w.cos);
      term.post_im.push_back(w.sin);
    }
    // kernel_m at index m mod L for -(n - 1) <= m < outputs, divided by L (exact).
    term.kernel_re.assign(length, 0.0);
    term.kernel_im.assign(length, 0.0);
    const double scale = 1.0 / static_cast<double>(length);
    const auto set_kernel = [&](std::size_t at, std::size_t m) {
      const auto w = sin_cos(-0.5 * d * square(m));
      term.kernel_re[at] = w.cos * scale;
      term.kernel_im[at] = w.sin * scale;
    };
    for (std::size_t m = 0; m < outputs; ++m) set_kernel(m, m);
    for (std::size_t m = 1; m < n; ++m) set_kernel(length - m, m);
    spectrum_kernel::forward_fft(term.kernel_re.data(), term.kernel_im.data(), length,
                                 twiddle_re_.data(), twiddle_im_.data());
    term.cache.resize(outputs);
    terms_.push_back(std::move(term));
    size_work();
  }

  /// The lanes of the terms of(0), of(1), ... (single-run ones, the same
  /// component counts), positioned at lane 0's step.
  template <class Of>
  static SpectrumTermsOf gather(Of&& of) {
    const auto& first = of(0);
    SpectrumTermsOf out(first.dt_);
    for (std::size_t k = 1; k < simd::kLaneCount<T>; ++k) {
      const auto& terms = of(k).terms_;
      bool same = terms.size() == first.terms_.size();
      for (std::size_t g = 0; same && g < terms.size(); ++g) {
        same = terms[g].signal == first.terms_[g].signal &&
               terms[g].begin == first.terms_[g].begin && terms[g].end == first.terms_[g].end;
      }
      if (!same) throw std::logic_error("a batch's lanes have different spectrum components");
    }
    const auto lanes = [&](auto member) {
      const std::size_t n = member(first).size();
      std::vector<T> all(n);
      for (std::size_t i = 0; i < n; ++i) {
        all[i] = simd::gather<T>([&](std::size_t k) { return member(of(k))[i]; });
      }
      return all;
    };
    out.twiddle_re_ = first.twiddle_re_;  // the lengths' alone
    out.twiddle_im_ = first.twiddle_im_;
    out.omega_ = lanes([](const auto& one) -> const auto& { return one.omega_; });
    out.amplitude_ = lanes([](const auto& one) -> const auto& { return one.amplitude_; });
    out.phase_ = lanes([](const auto& one) -> const auto& { return one.phase_; });
    for (std::size_t g = 0; g < first.terms_.size(); ++g) {
      const auto& one = first.terms_[g];
      Term term;
      term.signal = one.signal;
      term.begin = one.begin;
      term.end = one.end;
      term.block = one.block;
      const auto table = [&](auto member) {
        return lanes([&](const auto& lane) -> const auto& { return member(lane.terms_[g]); });
      };
      term.pre_re = table([](const auto& t) -> const auto& { return t.pre_re; });
      term.pre_im = table([](const auto& t) -> const auto& { return t.pre_im; });
      term.post_re = table([](const auto& t) -> const auto& { return t.post_re; });
      term.post_im = table([](const auto& t) -> const auto& { return t.post_im; });
      term.kernel_re = table([](const auto& t) -> const auto& { return t.kernel_re; });
      term.kernel_im = table([](const auto& t) -> const auto& { return t.kernel_im; });
      term.cache.resize(one.cache.size());
      out.terms_.push_back(std::move(term));
    }
    out.size_work();
    if (!out.terms_.empty()) out.seek(first.step_);
    return out;
  }

  [[nodiscard]] bool empty() const { return terms_.empty(); }

  /// Positions the terms at t_k = k dt: a block from there.
  void seek(long long k) {
    step_ = k;
    for (Term& term : terms_) fill(term);
  }
  /// Moves from t_k to t_{k+1}: the next entry of each term's block, a new
  /// block when it is used up.
  void advance() {
    ++step_;
    for (Term& term : terms_) {
      if (step_ - term.first >= term.block) fill(term);
    }
  }

  /// Adds the terms at t_k, or at its midpoint, in the order they were added.
  void add_to(bool midpoint, ExogenousOf<T>& out) const {
    for (const Term& term : terms_) {
      const Value& v = term.cache[2 * static_cast<std::size_t>(step_ - term.first) + midpoint];
      add_to_signal(term.signal, v.value, v.rate, v.acceleration, out);
    }
  }

 private:
  template <class>
  friend class SpectrumTermsOf;

  /// Sum a sin, sum a w cos, -sum a w^2 sin (value, rate, acceleration).
  struct Value {
    T value{}, rate{}, acceleration{};
  };
  /// One term: components [begin, end) of the arrays, its transform's tables, and
  /// its values at the steps and midpoints of the block from step `first`.
  struct Term {
    std::size_t signal = 0, begin = 0, end = 0;
    long long block = 0;  // steps a block
    long long first = 0;
    std::vector<T> pre_re, pre_im;        // [n]
    std::vector<T> post_re, post_im;      // [2 block]
    std::vector<T> kernel_re, kernel_im;  // [L], transformed (bit-reversed order)
    std::vector<Value> cache;             // [2 block]: step, midpoint, step, ...
  };

  /// The work arrays, for the longest transform (two more for a reference's rate
  /// and acceleration): nothing is allocated per block.
  void size_work() {
    std::size_t longest = 0, references = 0;
    for (const Term& term : terms_) {
      longest = std::max(longest, term.kernel_re.size());
      if (term.signal < kChannels) references = 2;
    }
    for (std::size_t p = 0; p < 3; ++p) {
      const std::size_t size = p == 0 || references > 0 ? longest : 0;
      work_re_[p].assign(size, T{});
      work_im_[p].assign(size, T{});
    }
    sin_.resize(omega_.size());
    cos_.resize(omega_.size());
  }

  /// C_k = a_k (cos, sin)(w_k t + p_k) at t = step_ dt, evaluated directly.
  void phasors(const Term& term) {
    const double t = static_cast<double>(step_) * dt_;
    if constexpr (simd::kScalar<T>) {
      for (std::size_t i = term.begin; i < term.end; i += 2) {
        const std::size_t other = i + 1 < term.end ? i + 1 : i;
        const SinCos2 phasor = sin_cos(
            simd::Double2{omega_[i] * t + phase_[i], omega_[other] * t + phase_[other]});
        for (std::size_t k = 0; k < 2 && i + k < term.end; ++k) {
          sin_[i + k] = amplitude_[i + k] * phasor.sin[k];
          cos_[i + k] = amplitude_[i + k] * phasor.cos[k];
        }
      }
    } else {  // each lane as in the single run: sin_cos's lanes are independent
      for (std::size_t i = term.begin; i < term.end; ++i) {
        const SinCosOf<T> phasor = sin_cos(omega_[i] * t + phase_[i]);
        sin_[i] = amplitude_[i] * phasor.sin;
        cos_[i] = amplitude_[i] * phasor.cos;
      }
    }
  }

  /// work p = the convolution of (w_k^p C_k pre_k) with the kernel.
  void convolve(const Term& term, std::size_t p) {
    T* const re = work_re_[p].data();
    T* const im = work_im_[p].data();
    const std::size_t n = term.end - term.begin, length = term.kernel_re.size();
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t i = term.begin + k;
      T c = cos_[i], s = sin_[i];
      for (std::size_t power = 0; power < p; ++power) {
        c = c * omega_[i];
        s = s * omega_[i];
      }
      re[k] = c * term.pre_re[k] - s * term.pre_im[k];
      im[k] = c * term.pre_im[k] + s * term.pre_re[k];
    }
    for (std::size_t k = n; k < length; ++k) re[k] = im[k] = T{};
    const T* const kernel_re = term.kernel_re.data();
    const T* const kernel_im = term.kernel_im.data();
    const double* const twiddle_re = twiddle_re_.data();
    const double* const twiddle_im = twiddle_im_.data();
    if constexpr (simd::kScalar<T>) {
      spectrum_kernel::convolve_one(re, im, length, kernel_re, kernel_im, twiddle_re, twiddle_im);
    } else {
      spectrum_kernel::convolve(re, im, length, kernel_re, kernel_im, twiddle_re, twiddle_im);
    }
  }

  /// The term's block from step_: sum_k C_k e^{i w_k j h} at j = 0 ... 2 block - 1.
  void fill(Term& term) {
    term.first = step_;
    phasors(term);
    const bool reference = term.signal < kChannels;
    for (std::size_t p = 0; p < (reference ? 3 : 1); ++p) convolve(term, p);
    for (std::size_t j = 0; j < term.cache.size(); ++j) {
      const T pr = term.post_re[j], pi = term.post_im[j];
      Value& v = term.cache[j];
      v.value = pr * work_im_[0][j] + pi * work_re_[0][j];  // Im
      if (reference) {
        v.rate = pr * work_re_[1][j] - pi * work_im_[1][j];                // Re
        v.acceleration = -(pr * work_im_[2][j] + pi * work_re_[2][j]);  // -Im
      }
    }
  }

  double dt_;
  long long step_ = 0;
  std::vector<T> omega_, phase_, amplitude_;  // per component
  std::vector<T> sin_, cos_;                  // C_k at the block's first step
  std::vector<Term> terms_;
  // Each stage's twiddles for the longest transform (extend_twiddles): a
  // term's transform of length L reads the first L - 1.
  std::vector<double> twiddle_re_, twiddle_im_;
  std::vector<T> work_re_[3], work_im_[3];
};

}  // namespace quadsim

#pragma once
/// @file
/// The confidence weight C from a normalised uncertainty (ViTA Eq. for \f$\mathbf{C}\f$).

#include <string>

#include <vita/backend/backend.hpp>
#include <vita/config.hpp>
#include <vita/core/error.hpp>

namespace vita::uncertainty {

/// Maps a normalised uncertainty to the pixel-wise confidence weight.
///
/// \f[ \mathbf{C} = 1 - \alpha\,\tilde{u} \in [1 - \alpha, 1] \quad\text{for } \tilde u \in [0, 1] \f]
/// Paper: Section III-D, "Uncertainty Estimation", with \f$\tilde u = \tilde{\mathbf{p}}_{\text{var}}\f$;
/// at maximum uncertainty the traversability is attenuated to 1 − α of its value. Any uncertainty
/// measure (`variance`, `stddev`, `entropy`) normalised by `per_image_max` can be mapped.
///
/// Parameters: `alpha` (default 0.7, the paper's suppression strength; valid range [0, 1]) is read
/// at every call. α = 0 disables the suppression.
///
/// Shapes: element-wise; `normalized` is a tensor of any backend or a scalar. Throws
/// `vita::argument_error` for α outside [0, 1].
///
/// @code
/// auto c = vita::uncertainty::confidence{}(vita::uncertainty::per_image_max{}(u));
/// float ci = vita::uncertainty::confidence{0.5}(0.8f);   // 0.6
/// @endcode
struct confidence
{
    double alpha = 0.7;  ///< suppression strength α ∈ [0, 1]

    template <class Normalized>
    auto operator()(const Normalized& normalized) const
    {
        check();
        return formula(normalized);
    }

    /// Throws `vita::argument_error` unless α ∈ [0, 1].
    void check() const
    {
        if (!(alpha >= 0 && alpha <= 1))
            throw argument_error("argument 'alpha' is " + std::to_string(alpha) + " but must be in [0, 1]");
    }

    /// The formula without the parameter check (for a caller that ran `check()` once).
    template <class Normalized>
    VITA_INLINE auto formula(const Normalized& normalized) const
    {
        using B = backend_for_t<Normalized>;
        return B::sub(1.0, B::mul(normalized, alpha));
    }
};

}  // namespace vita::uncertainty

// SPDX-License-Identifier: MIT
#pragma once
// The result of looking up an instance's parameters: the parameters, or "none" when nothing
// plays at that index. It reads both like the parameters themselves (`p.weight`) and like
// an optional (`p.has_value()`, `if (p)`, `*p`, `p->weight`), so either habit works. "None"
// holds default parameters with a null animation, never garbage.

namespace anim {

template <class Parameters>
class parameters_lookup : public Parameters {
public:
    /// "None".
    parameters_lookup() = default;
    explicit parameters_lookup(const Parameters& found) : Parameters(found), found_(true) {}

    bool has_value() const noexcept { return found_; }
    explicit operator bool() const noexcept { return found_; }
    const Parameters& value() const noexcept { return *this; }
    const Parameters& operator*() const noexcept { return *this; }
    const Parameters* operator->() const noexcept { return this; }

private:
    bool found_ = false;
};

}  // namespace anim

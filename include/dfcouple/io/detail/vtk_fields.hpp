#pragma once
// The data model behind the VTK writers: named attribute arrays over a fixed
// number of tuples (one per point, or one per cell), and the builder calls
// that point data and cell data share. Values are copied in, so the caller's
// arrays may change or die before write().
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "dfcouple/core/error.hpp"
#include "dfcouple/core/types.hpp"

namespace dfcouple::io::detail {

enum class VtkType { float64, int32, int64 };

[[nodiscard]] constexpr std::string_view vtk_type_name(VtkType t) noexcept {
    switch (t) {
        case VtkType::float64: return "Float64";
        case VtkType::int32: return "Int32";
        case VtkType::int64: return "Int64";
    }
    return "Float64";
}

/// One DataArray: `components` values per tuple as written (1; 3 for a 2D
/// vector with z = 0; 9 for a tensor), tuple after tuple.
struct Field {
    std::string name;
    VtkType type = VtkType::float64;
    int components = 1;
    std::vector<real> reals;         // float64 fields
    std::vector<std::int64_t> ints;  // int32 and int64 fields
};

/// VTK 9.1's ASCII reader reads "nan" and "inf" back correctly (tests/check_vtk.py
/// checks it) but turns "-inf" into +inf without a word (seen with Debian's
/// VTK 9.1.0), so -inf is refused here rather than written as a wrong value.
inline void check_writable(std::string_view what, std::size_t tuple, int component, real x) {
    if (std::isinf(x) && x < 0)
        throw input_error(
            fmt::format("dfcouple: {} = -inf at tuple {}, component {}: VTK's ASCII reader would read it back as +inf "
                        "(nan and +inf are written as they are)",
                        what, tuple, component));
}

class FieldList {
public:
    /// `kind` is "point" or "cell", for messages.
    explicit FieldList(std::string_view kind) : kind_(kind) {}

    [[nodiscard]] std::size_t count() const noexcept { return count_; }
    [[nodiscard]] const std::vector<Field>& fields() const noexcept { return fields_; }

    /// Sets the tuple count; `meaning` says what one tuple is ("one per point").
    /// Changing it under existing fields would make them wrong, so that is refused.
    void set_count(std::size_t count, std::string meaning, std::string_view caller) {
        if (!fields_.empty() && count != count_)
            throw state_error(
                fmt::format("dfcouple: {}() changes the {} count from {} to {} after {} field '{}' was added: "
                            "give the geometry first, then the fields",
                            caller, kind_, count_, count, kind_, fields_.front().name));
        count_ = count;
        meaning_ = std::move(meaning);
    }

    void scalar(std::string_view name, std::span<const real> v) {
        check_new(name, v.size());
        const std::string what = label(name);
        for (std::size_t i = 0; i < v.size(); ++i) check_writable(what, i, 0, v[i]);
        push(name, VtkType::float64, 1).reals.assign(v.begin(), v.end());
    }

    void vector(std::string_view name, std::span<const Vec2> v) {
        check_new(name, v.size());
        const std::string what = label(name);
        for (std::size_t i = 0; i < v.size(); ++i)
            for (int k = 0; k < 2; ++k) check_writable(what, i, k, v[i][k]);
        std::vector<real>& out = push(name, VtkType::float64, 3).reals;
        out.reserve(3 * v.size());
        for (const Vec2& x : v) out.insert(out.end(), {x.x(), x.y(), 0.0});
    }

    /// The full 3x3 tensor, row by row, which ParaView recognises as a tensor
    /// (eigenvalues, invariants); in-plane shear xy, out-of-plane normal zz.
    /// Components in messages: 0 xx, 1 yy, 2 zz, 3 xy.
    void tensor(std::string_view name, std::span<const SymTensor> v) {
        check_new(name, v.size());
        const std::string what = label(name);
        for (std::size_t i = 0; i < v.size(); ++i) {
            const real c[4] = {v[i].xx, v[i].yy, v[i].zz, v[i].xy};
            for (int k = 0; k < 4; ++k) check_writable(what, i, k, c[k]);
        }
        std::vector<real>& out = push(name, VtkType::float64, 9).reals;
        out.reserve(9 * v.size());
        for (const SymTensor& t : v) out.insert(out.end(), {t.xx, t.xy, 0.0, t.xy, t.yy, 0.0, 0.0, 0.0, t.zz});
    }

    void ints(std::string_view name, std::span<const std::int32_t> v) {
        check_new(name, v.size());
        push(name, VtkType::int32, 1).ints.assign(v.begin(), v.end());
    }
    void ints(std::string_view name, std::span<const std::int64_t> v) {
        check_new(name, v.size());
        push(name, VtkType::int64, 1).ints.assign(v.begin(), v.end());
    }

private:
    [[nodiscard]] std::string label(std::string_view name) const { return fmt::format("{} field '{}'", kind_, name); }

    // Every check runs before push(), so a refused field leaves the list as it was.
    void check_new(std::string_view name, std::size_t given) const {
        if (name.empty()) throw input_error(fmt::format("dfcouple: a {} field has an empty name", kind_));
        for (const Field& f : fields_)
            if (f.name == name) throw input_error(fmt::format("dfcouple: {} is given twice", label(name)));
        if (given != count_)
            throw input_error(
                fmt::format("dfcouple: {} has {} values, expected {} ({})", label(name), given, count_, meaning_));
    }

    Field& push(std::string_view name, VtkType type, int components) {
        Field& f = fields_.emplace_back();
        f.name = name;
        f.type = type;
        f.components = components;
        return f;
    }

    std::string kind_;
    std::size_t count_ = 0;
    std::string meaning_ = "no geometry given yet";
    std::vector<Field> fields_;
};

/// The point_*/cell_* builder calls, shared by VtpWriter and VtuWriter
/// (CRTP so that each returns the writer itself and calls chain).
template <class Writer>
class AttributeBuilder {
public:
    /// One value per point (or cell).
    Writer& point_scalar(std::string_view name, std::span<const real> v) {
        point_.scalar(name, v);
        return self();
    }
    /// A 2D vector per point, written with z = 0.
    Writer& point_vector(std::string_view name, std::span<const Vec2> v) {
        point_.vector(name, v);
        return self();
    }
    /// A stress or strain per point, written as a 3x3 tensor.
    Writer& point_tensor(std::string_view name, std::span<const SymTensor> v) {
        point_.tensor(name, v);
        return self();
    }
    /// Integer ids or flags; the VTK type follows the element type (Int32, Int64).
    Writer& point_int(std::string_view name, std::span<const std::int32_t> v) {
        point_.ints(name, v);
        return self();
    }
    Writer& point_int(std::string_view name, std::span<const std::int64_t> v) {
        point_.ints(name, v);
        return self();
    }

    Writer& cell_scalar(std::string_view name, std::span<const real> v) {
        cell_.scalar(name, v);
        return self();
    }
    Writer& cell_vector(std::string_view name, std::span<const Vec2> v) {
        cell_.vector(name, v);
        return self();
    }
    Writer& cell_tensor(std::string_view name, std::span<const SymTensor> v) {
        cell_.tensor(name, v);
        return self();
    }
    Writer& cell_int(std::string_view name, std::span<const std::int32_t> v) {
        cell_.ints(name, v);
        return self();
    }
    Writer& cell_int(std::string_view name, std::span<const std::int64_t> v) {
        cell_.ints(name, v);
        return self();
    }

    [[nodiscard]] std::size_t point_count() const noexcept { return point_.count(); }
    [[nodiscard]] std::size_t cell_count() const noexcept { return cell_.count(); }

protected:
    AttributeBuilder() = default;
    Writer& self() noexcept { return static_cast<Writer&>(*this); }

    FieldList point_{"point"};
    FieldList cell_{"cell"};
};

}  // namespace dfcouple::io::detail

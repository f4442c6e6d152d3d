// CarriedState: the list of what a simulation carries from one step to the next (time, step count, every
// per-particle array, the solver's warm-start and step-length scalars), each piece named once where it is
// declared. Simulation::save_state() copies the listed memory out and load_state() back in; nothing else
// is needed to continue a run bit for bit.
#pragma once
#include <cstddef>
#include <string>
#include <type_traits>
#include <vector>

namespace rivulet {

/// One named piece of carried memory.
struct CarriedField {
    std::string name;  ///< Unique name ("time", "fluid.x", "dfsph.kappa", ...).
    void* data;        ///< Its bytes.
    size_t bytes;      ///< Their number.
    size_t element;    ///< Bytes per particle of a per-particle array; 0 for a scalar.
};

/// The fields a world and its solver list (World::carried_state, PressureSolver::carried_state).
class CarriedState {
public:
    /// Lists a scalar (any trivially copyable value).
    template <class T>
    void scalar(const std::string& name, T& value) {
        static_assert(std::is_trivially_copyable_v<T>, "carried as raw bytes");
        fields_.push_back({name, &value, sizeof(T), 0});
    }
    /// Lists a per-particle array (its present size is the one saved and expected on load).
    template <class T>
    void array(const std::string& name, std::vector<T>& values) {
        static_assert(std::is_trivially_copyable_v<T>, "carried as raw bytes");
        fields_.push_back({name, values.data(), values.size() * sizeof(T), sizeof(T)});
    }
    /// The fields in the order listed.
    const std::vector<CarriedField>& fields() const { return fields_; }

private:
    std::vector<CarriedField> fields_;
};

}  // namespace rivulet

#pragma once
// The contact model and the one table of its choosable sub-models. The normal force is fixed: a
// Hooke spring with a viscoelastic dashpot (docs/dem.md, "Contact law"), written once in
// contact_laws.hpp and called directly by the contact kernels. Only the tangential law is a real
// choice; names map to implementations only here, and the kernels switch on the resolved enum
// outside their inner loops (a template parameter), so there is no dispatch per contact.
#include <string>
#include <vector>

namespace granseg::dem {

enum class TangentialModel { linear_history, frictionless };

struct TangentialSubModel {
  const char* name;
  TangentialModel model;
  const char* description;
};

// Every tangential sub-model granseg knows.
const std::vector<TangentialSubModel>& tangential_sub_models();
// The sub-model called `name`; InputError naming `pointer`, the value, the choices and the
// closest name ("did you mean") when unknown.
const TangentialSubModel& find_tangential_sub_model(const std::string& name, const std::string& pointer);

// The names /dem/contact/normal and /dem/contact/damping accept. Each key has one value: the keys
// stay so that existing cases and the resolved cases stored in outputs read as before.
inline constexpr const char* normal_law_name = "hooke";
inline constexpr const char* damping_law_name = "viscoelastic";
// InputError naming `pointer` unless `name` is `fixed_name`, the one law granseg has for `key`.
void require_fixed_contact_law(const std::string& key, const std::string& fixed_name, const std::string& name,
                               const std::string& pointer);

struct ContactModel {
  TangentialModel tangential = TangentialModel::linear_history;
};

}  // namespace granseg::dem

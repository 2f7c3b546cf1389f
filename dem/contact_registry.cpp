#include "dem/contact_registry.hpp"

#include "common/errors.hpp"
#include "common/json_input.hpp"

namespace granseg::dem {

const std::vector<ContactSubModel>& contact_sub_models() {
  static const std::vector<ContactSubModel> table = {
      {ContactSlot::normal, "hooke", static_cast<int>(NormalModel::hooke),
       "linear spring k_n delta, k_n = kappa m_eff (one collision time for every pair)"},
      {ContactSlot::damping, "viscoelastic", static_cast<int>(DampingModel::viscoelastic),
       "linear dashpot gamma_n m_eff along the normal, gamma_n from the restitution coefficient"},
      {ContactSlot::tangential, "linear_history", static_cast<int>(TangentialModel::linear_history),
       "tangential spring with history and damping, capped at mu f_n (Cundall-Strack)"},
      {ContactSlot::tangential, "frictionless", static_cast<int>(TangentialModel::frictionless),
       "no tangential force"},
  };
  return table;
}

std::vector<std::string> contact_sub_model_names(ContactSlot slot) {
  std::vector<std::string> names;
  for (const auto& model : contact_sub_models())
    if (model.slot == slot) names.emplace_back(model.name);
  return names;
}

const ContactSubModel& find_contact_sub_model(ContactSlot slot, const std::string& name,
                                              const std::string& pointer) {
  for (const auto& model : contact_sub_models())
    if (model.slot == slot && name == model.name) return model;
  const auto names = contact_sub_model_names(slot);
  std::string message = pointer + ": unknown contact sub-model \"" + name + "\"";
  const std::string hint = closest_name(name, names);
  if (!hint.empty()) message += ", did you mean \"" + hint + "\"?";
  message += " (known:";
  for (const auto& n : names) message += " " + n;
  message += ")";
  throw InputError(message);
}

}  // namespace granseg::dem

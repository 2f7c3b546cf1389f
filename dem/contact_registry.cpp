#include "dem/contact_registry.hpp"

#include "common/errors.hpp"
#include "common/json_input.hpp"
#include "common/name_lookup.hpp"

namespace granseg::dem {

const std::vector<TangentialSubModel>& tangential_sub_models() {
  static const std::vector<TangentialSubModel> table = {
      {"linear_history", TangentialModel::linear_history,
       "tangential spring with history and damping, capped at mu f_n (Cundall-Strack)"},
      {"frictionless", TangentialModel::frictionless, "no tangential force"},
  };
  return table;
}

const TangentialSubModel& find_tangential_sub_model(const std::string& name, const std::string& pointer) {
  return find_named(tangential_sub_models(), name, "contact sub-model", pointer);
}

void require_fixed_contact_law(const std::string& key, const std::string& fixed_name, const std::string& name,
                               const std::string& pointer) {
  if (name == fixed_name) return;
  throw InputError(pointer + ": granseg has one " + key + " law, \"" + fixed_name + "\", got \"" + name + "\"");
}

}  // namespace granseg::dem

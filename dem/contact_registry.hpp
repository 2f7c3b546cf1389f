#pragma once
// The one table of contact sub-models, one slot each (normal, damping, tangential), as in LAMMPS
// GRANULAR. Names map to implementations only here; the pair loop switches on the resolved enum
// outside its inner loop, so there is no dispatch per contact.
#include <string>
#include <vector>

namespace granseg::dem {

enum class ContactSlot { normal, damping, tangential };
enum class NormalModel { hooke };
enum class DampingModel { viscoelastic };
enum class TangentialModel { linear_history, frictionless };

struct ContactSubModel {
  ContactSlot slot;
  const char* name;
  int code;  // the enum value within its slot
  const char* description;
};

// Every sub-model granseg knows.
const std::vector<ContactSubModel>& contact_sub_models();
// Names available for a slot (for help texts and errors).
std::vector<std::string> contact_sub_model_names(ContactSlot slot);
// The sub-model of `slot` called `name`; InputError naming `pointer`, the value, the choices and
// the closest name ("did you mean") when unknown.
const ContactSubModel& find_contact_sub_model(ContactSlot slot, const std::string& name,
                                              const std::string& pointer);

struct ContactModel {
  NormalModel normal = NormalModel::hooke;
  DampingModel damping = DampingModel::viscoelastic;
  TangentialModel tangential = TangentialModel::linear_history;
};

}  // namespace granseg::dem

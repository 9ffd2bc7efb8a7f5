#include "dem/contact_laws.h"

#include <fmt/format.h>

#include "core/error.h"

namespace clinker::dem {

const std::vector<ContactLawInfo>& contact_law_registry() {
  static const std::vector<ContactLawInfo> registry = {
      {LammpsHertzHistory::kName, LawId::kLammpsHertzHistory, "",
       "kn (Pa), kt (Pa), gamma_n, gamma_t (1/(m s)), friction", LammpsHertzHistory::kRolling,
       "LAMMPS pair_style gran/hertz/history (Brilliantov et al., Phys. Rev. E 53, 5382, 1996; "
       "Silbert et al., Phys. Rev. E 64, 051302, 2001)"},
      {HertzMindlin::kName, LawId::kHertzMindlin, "hertz",
       "E*, G* (Pa), friction, gamma_n, gamma_t (N s/m) or restitution, rolling friction, "
       "work of adhesion (J/m^2)",
       HertzMindlin::kRolling,
       "Hertz 1882; Mindlin, J. Appl. Mech. 16, 259 (1949); Cundall & Strack, Geotechnique 29, "
       "47 (1979); Tsuji, Tanaka & Ishida, Powder Technol. 71, 239 (1992)"},
      {LinearSpringDashpot::kName, LawId::kLinear, "",
       "kn, kt (N/m), restitution, friction, rolling friction, work of adhesion (J/m^2)",
       LinearSpringDashpot::kRolling, "Cundall & Strack, Geotechnique 29, 47 (1979)"},
  };
  return registry;
}

const ContactLawInfo& contact_law_info(LawId id) {
  for (const auto& row : contact_law_registry()) {
    if (row.id == id) return row;
  }
  throw ConfigError(fmt::format("dem: no contact law of id {}", int(id)));
}

std::string_view law_name(LawId id) { return contact_law_info(id).name; }

LawId find_contact_law(std::string_view name, std::string_view where) {
  std::string choices;
  for (const auto& row : contact_law_registry()) {
    if (row.name == name) return row.id;
    std::string_view rest = row.aliases;
    while (!rest.empty()) {
      const std::size_t comma = rest.find(',');
      if (rest.substr(0, comma) == name) return row.id;
      rest = comma == std::string_view::npos ? std::string_view{} : rest.substr(comma + 1);
    }
    choices += fmt::format("{}\"{}\"", choices.empty() ? "" : ", ", row.name);
    if (!row.aliases.empty()) choices += fmt::format(" (also \"{}\")", row.aliases);
  }
  throw ConfigError(
      fmt::format("{} = \"{}\": not a contact law; choices: {}", where, name, choices));
}

LawParams PairLaw::params() const {
  switch (law) {
    case LawId::kLammpsHertzHistory:
      return lammps_hertz_history;
    case LawId::kHertzMindlin:
      return hertz_mindlin;
    case LawId::kLinear:
      break;
  }
  return linear;
}

namespace {

PairLaw pair_law_of(const LawParams& p) {
  PairLaw out;
  out.law = LawId(p.index());
  std::visit(
      [&](const auto& prm) {
        using P = std::decay_t<decltype(prm)>;
        if constexpr (std::is_same_v<P, LammpsHertzHistory::Params>) out.lammps_hertz_history = prm;
        if constexpr (std::is_same_v<P, HertzMindlin::Params>) out.hertz_mindlin = prm;
        if constexpr (std::is_same_v<P, LinearSpringDashpot::Params>) out.linear = prm;
      },
      p);
  return out;
}

template <class L>
LawTable<L> single_law_table(int n, const std::vector<LawParams>& pairs) {
  LawTable<L> t;
  t.n_materials = n;
  for (const auto& p : pairs) t.pair.push_back(std::get<typename L::Params>(p));
  return t;
}

}  // namespace

ContactModel make_contact_model(int n, const std::vector<LawParams>& pairs) {
  if (n < 1 || pairs.size() != std::size_t(n) * std::size_t(n)) {
    throw ConfigError(fmt::format("dem: a contact table of {} materials needs {} pairs, got {}", n,
                                  n * n, pairs.size()));
  }
  bool one_law = true;
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < n; ++b) {
      const auto& ab = pairs[std::size_t(a * n + b)];
      const auto& ba = pairs[std::size_t(b * n + a)];
      if (ab.index() != ba.index()) {
        throw ConfigError(fmt::format(
            "dem: the contact table gives materials ({}, {}) the law {} and ({}, {}) the law {}; "
            "a pair has one law",
            a, b, law_name(LawId(ab.index())), b, a, law_name(LawId(ba.index()))));
      }
      one_law = one_law && ab.index() == pairs[0].index();
    }
  }
  if (one_law) {
    switch (LawId(pairs[0].index())) {
      case LawId::kLammpsHertzHistory:
        return single_law_table<LammpsHertzHistory>(n, pairs);
      case LawId::kHertzMindlin:
        return single_law_table<HertzMindlin>(n, pairs);
      case LawId::kLinear:
        return single_law_table<LinearSpringDashpot>(n, pairs);
    }
  }
  PairLawTable t;
  t.n_materials = n;
  for (const auto& p : pairs) t.pair.push_back(pair_law_of(p));
  return t;
}

int n_materials(const ContactModel& model) {
  return std::visit([](const auto& t) { return t.n_materials; }, model);
}

LawParams params_of(const ContactModel& model, int a, int b) {
  return std::visit(
      [&](const auto& t) -> LawParams {
        if constexpr (std::is_same_v<std::decay_t<decltype(t)>, PairLawTable>) {
          return t.at(a, b).params();
        } else {
          return t.at(a, b);
        }
      },
      model);
}

LawId law_of(const ContactModel& model, int a, int b) {
  return LawId(params_of(model, a, b).index());
}

PairLawTable per_pair_table(const ContactModel& model) {
  if (const auto* t = std::get_if<PairLawTable>(&model)) return *t;
  PairLawTable out;
  out.n_materials = n_materials(model);
  for (int a = 0; a < out.n_materials; ++a) {
    for (int b = 0; b < out.n_materials; ++b)
      out.pair.push_back(pair_law_of(params_of(model, a, b)));
  }
  return out;
}

std::string contact_law_name(const ContactModel& model) {
  if (const auto* t = std::get_if<PairLawTable>(&model)) {
    bool used[kLawCount] = {};
    for (const auto& p : t->pair) used[int(p.law)] = true;
    std::string names;
    for (int k = 0; k < kLawCount; ++k) {
      if (used[k]) names += fmt::format("{}{}", names.empty() ? "" : ", ", law_name(LawId(k)));
    }
    return fmt::format("per pair ({})", names);
  }
  return std::string(law_name(LawId(model.index())));
}

}  // namespace clinker::dem

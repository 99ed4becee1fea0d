#pragma once
// A table of named factories: what a spec on the command line or in a file names ("builtin",
// "torchscript:FILE", "hash-512"), how to make it, and one error listing the names when nothing
// matches. Text encoders, segmenters and perception sources are chosen through one each; a
// program adds its own entries at start-up (add() is not thread-safe; find() and make() are).
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "og/core/error.hpp"

namespace og {

template <class Product, class... Args>
class Registry {
 public:
  /// Makes the product from the spec's argument ("" when the spec is the bare name).
  using Factory = std::function<Product(const std::string& argument, Args...)>;
  struct Entry {
    std::string name;     ///< "builtin", "torchscript", "hash"
    char separator = 0;   ///< between name and argument (':' or '-'); 0 = takes no argument
    std::string form;     ///< how a spec names it, for messages: "torchscript:FILE"
    Factory make;
  };

  /// `what` names the kind in errors ("text encoder").
  explicit Registry(std::string what) : what_(std::move(what)) {}

  /// Adds an entry; one of the same name is replaced (a program may override a built-in).
  void add(Entry entry) {
    for (Entry& e : entries_)
      if (e.name == entry.name) {
        e = std::move(entry);
        return;
      }
    entries_.push_back(std::move(entry));
  }

  /// The entry `spec` names: its name alone, or its name, its separator and an argument
  /// (stored in `argument`). Null when none does.
  const Entry* find(const std::string& spec, std::string* argument = nullptr) const {
    for (const Entry& e : entries_) {
      if (spec == e.name) {
        if (argument) argument->clear();
        return &e;
      }
      if (e.separator != 0 && spec.size() > e.name.size() + 1 && spec.compare(0, e.name.size(), e.name) == 0 &&
          spec[e.name.size()] == e.separator) {
        if (argument) *argument = spec.substr(e.name.size() + 1);
        return &e;
      }
    }
    return nullptr;
  }
  bool contains(const std::string& spec) const { return find(spec) != nullptr; }

  /// Makes what `spec` names; InputError "unknown <what> 'spec' (this program has: …)" else.
  Product make(const std::string& spec, Args... args) const {
    std::string argument;
    const Entry* e = find(spec, &argument);
    if (!e) throw InputError("unknown " + what_ + " '" + spec + "' (this program has " + forms() + ")");
    return e->make(argument, std::forward<Args>(args)...);
  }

  /// The entries' forms, comma-separated, in the order they were added.
  std::string forms() const {
    std::string s;
    for (const Entry& e : entries_) s += (s.empty() ? "" : ", ") + (e.form.empty() ? e.name : e.form);
    return s;
  }
  const std::vector<Entry>& entries() const noexcept { return entries_; }

 private:
  std::string what_;
  std::vector<Entry> entries_;
};

}  // namespace og

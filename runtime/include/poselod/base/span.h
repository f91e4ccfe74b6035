// SPDX-License-Identifier: MIT
#pragma once

// Minimal C++17 span: a pointer and a count, no ownership. Views of caller-owned SoA streams.

#include <cstddef>
#include <type_traits>
#include <vector>

namespace poselod {

template <class T>
class span {
 public:
  using element_type = T;
  using value_type = std::remove_cv_t<T>;

  constexpr span() = default;
  constexpr span(T* data, size_t size) : data_(data), size_(size) {}
  template <class U, class = std::enable_if_t<std::is_convertible<U (*)[], T (*)[]>::value>>
  constexpr span(const span<U>& other) : data_(other.data()), size_(other.size()) {}
  template <class A>
  span(std::vector<value_type, A>& v) : data_(v.data()), size_(v.size()) {}
  template <class A, class = std::enable_if_t<std::is_const<T>::value, A>>
  span(const std::vector<value_type, A>& v) : data_(v.data()), size_(v.size()) {}

  constexpr T* data() const { return data_; }
  constexpr size_t size() const { return size_; }
  constexpr bool empty() const { return size_ == 0; }
  constexpr T& operator[](size_t i) const { return data_[i]; }
  constexpr T* begin() const { return data_; }
  constexpr T* end() const { return data_ + size_; }
  constexpr span subspan(size_t offset, size_t count) const { return span(data_ + offset, count); }

 private:
  T* data_ = nullptr;
  size_t size_ = 0;
};

}  // namespace poselod

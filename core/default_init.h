// A vector whose resize() leaves trivial elements unwritten (default-initialised, not zeroed), so
// a large array's pages are first touched by the code that fills it: in parallel, where a zeroing
// resize would fault them in on one thread.
#pragma once

#include <memory>
#include <type_traits>
#include <utility>
#include <vector>

namespace gpm {

template <typename T, typename Base = std::allocator<T>> class DefaultInitAllocator : public Base {
    using Traits = std::allocator_traits<Base>;

public:
    template <typename U> struct rebind {
        using other = DefaultInitAllocator<U, typename Traits::template rebind_alloc<U>>;
    };
    using Base::Base;
    DefaultInitAllocator() = default;
    template <typename U, typename B>
    DefaultInitAllocator(const DefaultInitAllocator<U, B>& o) noexcept : Base(o) {}
    // What resize() calls: default-initialisation, which writes nothing for trivial types.
    template <typename U>
    void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
        ::new (static_cast<void*>(p)) U;
    }
    template <typename U, typename... Args> void construct(U* p, Args&&... args) {
        Traits::construct(static_cast<Base&>(*this), p, std::forward<Args>(args)...);
    }
};

template <typename T> using DefaultInitVector = std::vector<T, DefaultInitAllocator<T>>;

} // namespace gpm

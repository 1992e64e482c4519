// SPDX-License-Identifier: GPL-3.0-or-later
//
// The global operator new of the bake fuzzer and its replay, standing in
// for a machine's allocator.  A forged file (a mutation with its checksum
// stamped again) makes OpenVDB ask for whatever a length in it says; on a
// machine, a request past what it has fails with std::bad_alloc, which the
// readers turn into "out of memory".  AddressSanitizer's own operator new
// aborts on such a request instead, so here a request over 1 GiB throws as
// the machine's would; smaller ones go to malloc, where ASan still guards
// every byte.
#include <cstdlib>
#include <new>

static void *allocate(std::size_t n)
{
	if (n > (std::size_t(1) << 30))
		throw std::bad_alloc();
	void *p = std::malloc(n ? n : 1);
	if (!p)
		throw std::bad_alloc();
	return p;
}

void *operator new(std::size_t n)
{
	return allocate(n);
}

void *operator new[](std::size_t n)
{
	return allocate(n);
}

void *operator new(std::size_t n, const std::nothrow_t &) noexcept
{
	try {
		return allocate(n);
	} catch (...) {
		return nullptr;
	}
}

void *operator new[](std::size_t n, const std::nothrow_t &) noexcept
{
	try {
		return allocate(n);
	} catch (...) {
		return nullptr;
	}
}

void operator delete(void *p) noexcept
{
	std::free(p);
}

void operator delete[](void *p) noexcept
{
	std::free(p);
}

void operator delete(void *p, std::size_t) noexcept
{
	std::free(p);
}

void operator delete[](void *p, std::size_t) noexcept
{
	std::free(p);
}

/* no_heap guard: firmware and board images never allocate. If anything references the C or
 * C++ heap, the archive member defining it gets linked and one of these asserts fails the link,
 * naming the symbol. Applies to debug and release images alike. */
ASSERT(!DEFINED(malloc), "no_heap: malloc is referenced by this image")
ASSERT(!DEFINED(_malloc_r), "no_heap: _malloc_r is referenced by this image")
ASSERT(!DEFINED(calloc), "no_heap: calloc is referenced by this image")
ASSERT(!DEFINED(realloc), "no_heap: realloc is referenced by this image")
ASSERT(!DEFINED(free), "no_heap: free is referenced by this image")
ASSERT(!DEFINED(_free_r), "no_heap: _free_r is referenced by this image")
ASSERT(!DEFINED(sbrk), "no_heap: sbrk is referenced by this image")
ASSERT(!DEFINED(_sbrk), "no_heap: _sbrk is referenced by this image")
ASSERT(!DEFINED(_sbrk_r), "no_heap: _sbrk_r is referenced by this image")
ASSERT(!DEFINED(_Znwj), "no_heap: operator new is referenced by this image")
ASSERT(!DEFINED(_Znaj), "no_heap: operator new[] is referenced by this image")
ASSERT(!DEFINED(_ZnwjRKSt9nothrow_t), "no_heap: operator new(nothrow) is referenced by this image")
ASSERT(!DEFINED(_ZnwjSt11align_val_t), "no_heap: aligned operator new is referenced by this image")
ASSERT(!DEFINED(_ZdlPv), "no_heap: operator delete is referenced by this image")
ASSERT(!DEFINED(_ZdlPvj), "no_heap: sized operator delete is referenced by this image")
ASSERT(!DEFINED(_ZdaPv), "no_heap: operator delete[] is referenced by this image")

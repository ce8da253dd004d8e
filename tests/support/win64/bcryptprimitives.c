/* Test-only stand-in for Windows' bcryptprimitives.dll, which Wine 8 lacks: Rust's std (the
 * FMUs' win64 DLLs) imports ProcessPrng from it, as on Windows 10 and later. Built with
 *   x86_64-w64-mingw32-gcc -shared -O2 tests/win64/bcryptprimitives.c -ladvapi32 -o bcryptprimitives.dll
 * and put next to the master's .exe under wine only; real Windows has the DLL. */
#include <windows.h>

BOOLEAN WINAPI SystemFunction036(PVOID buffer, ULONG length); /* RtlGenRandom, advapi32 */

__declspec(dllexport) BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T length) {
    while (length > 0) {
        ULONG chunk = length > 0x40000000 ? 0x40000000 : (ULONG)length;
        if (!SystemFunction036(data, chunk)) return FALSE;
        data += chunk;
        length -= chunk;
    }
    return TRUE;
}

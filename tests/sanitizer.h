// TSAO_TEST_ASAN: 1 in the AddressSanitizer build (the asan preset), for the few checks that
// mean nothing under it (resident memory, which its quarantine inflates).
#ifndef TSAO_TESTS_SANITIZER_H
#define TSAO_TESTS_SANITIZER_H

// True in the AddressSanitizer build (the asan preset).
#if defined(__SANITIZE_ADDRESS__)
#define TSAO_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define TSAO_TEST_ASAN 1
#endif
#endif
#ifndef TSAO_TEST_ASAN
#define TSAO_TEST_ASAN 0
#endif

#endif

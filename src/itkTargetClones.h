/*=========================================================================
 *
 *  Copyright LightFieldDRR contributors
 *
 *  Licensed under the Apache License, Version 2.0 (the "License");
 *  you may not use this file except in compliance with the License.
 *  You may obtain a copy of the License at
 *
 *         http://www.apache.org/licenses/LICENSE-2.0.txt
 *
 *  Unless required by applicable law or agreed to in writing, software
 *  distributed under the License is distributed on an "AS IS" BASIS,
 *  WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
 *  See the License for the specific language governing permissions and
 *  limitations under the License.
 *
 *=========================================================================*/
// Private to the library (src/, not installed): the per-processor clones of its hot loops.
#ifndef itkTargetClones_h
#define itkTargetClones_h

// GCC clones a function marked LFDRR_TARGET_CLONES per x86-64 level (AVX-512, AVX2, baseline) and picks one at
// load time. clang 14 (the fuzz build) clones no templates and knows no "x86-64-v4" CPU test, so it gets the
// baseline alone, as do ThreadSanitizer builds (the clones' resolver runs, instrumented, while the library is
// loaded, before TSan is up, and crashes). A cloned function gives the same bits in every clone only where its
// arithmetic says how (fixed lanes, no contraction): see each one.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_THREAD__)
#  define LFDRR_TARGET_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#  define LFDRR_HAVE_CLONES 1
#else
#  define LFDRR_TARGET_CLONES
#endif

#endif

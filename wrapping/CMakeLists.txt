# Python wrapping for ITK builds with ITK_WRAPPING on (Debian's ITK 5.2 has it off; the standalone build
# ignores this folder).
itk_wrap_module(LightFieldDRR)
itk_auto_load_submodules()
itk_end_wrap_module()

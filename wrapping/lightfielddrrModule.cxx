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
// The lightfielddrr Python module (pybind11 + NumPy): its documentation, its Error exception and the
// translation of C++ refusals to it; each class and its functions are added by their own file
// (lightfielddrrPython.h lists them).
#include "lightfielddrrPython.h"

PYBIND11_MODULE(lightfielddrr, m)
{
  m.doc() = "LightFieldDRR: DRRs by exact ray casting or from a light slab, and 2D-3D registration of a "
            "radiograph. Arrays are float32; a DRR or radiograph has shape (rows, columns) = (v, u).";
  m.attr("__version__") = "0.1.0";

  static py::exception<itk::ExceptionObject> error(m, "Error", PyExc_ValueError);
  error.doc() = "Bad input: the message names the file or argument and what is wrong with it.";
  // A message may quote bytes of a damaged file that are not UTF-8: they are shown escaped (\xNN), not lost.
  static const auto raise = [](const std::string & message) {
    PyObject * text = PyUnicode_DecodeUTF8(message.data(), static_cast<Py_ssize_t>(message.size()), "backslashreplace");
    PyErr_SetObject(error.ptr(), text);
    Py_XDECREF(text);
  };
  py::register_exception_translator([](std::exception_ptr p) {
    try
    {
      if (p)
      {
        std::rethrow_exception(p);
      }
    }
    catch (const lightfielddrr::Error & e)
    {
      raise(e.what());
    }
    catch (const itk::ExceptionObject & e)
    {
      raise(itk::OneLineDescription(e.GetDescription()));
    }
  });

  // In this order: a signature names a class by its Python name only once the class is added.
  lightfielddrr::AddCT(m);
  lightfielddrr::AddGeometry(m);
  lightfielddrr::AddSlab(m);
  lightfielddrr::AddDRR(m);
  lightfielddrr::AddRegistration(m);
}

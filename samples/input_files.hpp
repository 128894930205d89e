// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// What the samples' inputs name: an image, a folder of images or a glob pattern; and options given
// without their value.

#ifndef MICRODISTORT_SAMPLES_INPUT_FILES_HPP
#define MICRODISTORT_SAMPLES_INPUT_FILES_HPP

#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/core/utils/filesystem.hpp>

#include <algorithm>
#include <cctype>
#include <initializer_list>
#include <iostream>
#include <string>
#include <vector>

namespace input_files {

//! Whether `path` ends with one of `extensions` (".png"), whatever the case.
inline bool hasExtension(const std::string& path, std::initializer_list<const char*> extensions)
{
    std::string lower = path;
    std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return (char)std::tolower(c); });
    for (const char* e : extensions)
    {
        const std::string ext(e);
        if (lower.size() > ext.size() && lower.compare(lower.size() - ext.size(), ext.size(), ext) == 0)
            return true;
    }
    return false;
}

//! The image files an input names, sorted: itself, the images of a folder, or a pattern's matches.
inline std::vector<std::string> imageFiles(const std::string& input)
{
    std::vector<cv::String> found;
    if (cv::utils::fs::isDirectory(input))
        cv::glob(cv::utils::fs::join(input, "*"), found, false);
    else if (input.find_first_of("*?") != std::string::npos)
        cv::glob(input, found, false);
    else
        found.push_back(input);
    std::vector<std::string> images;
    for (const cv::String& f : found)
        if (hasExtension(f, { ".png", ".jpg", ".jpeg", ".tif", ".tiff", ".bmp", ".pgm", ".ppm", ".webp" }))
            images.push_back(f);
    std::sort(images.begin(), images.end());
    return images;
}

//! The file name without its folder.
inline std::string baseName(const std::string& path)
{
    const size_t slash = path.find_last_of("/\\");
    return slash == std::string::npos ? path : path.substr(slash + 1);
}

/** False, with a message, when one of the value options `names` was given without a value.
    cv::CommandLineParser wants "--out=folder": from "--out folder" it reads the value "true" and
    takes "folder" for an input, so the pictures would go to a folder named "true". */
inline bool optionValuesGiven(const cv::CommandLineParser& args, std::initializer_list<const char*> names)
{
    for (const char* name : names)
        if (args.has(name) && args.get<std::string>(name) == "true")
        {
            std::cerr << "option --" << name << " needs a value: write --" << name << "=<value>" << std::endl;
            return false;
        }
    return true;
}

} // namespace input_files

#endif

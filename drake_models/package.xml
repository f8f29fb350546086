<?xml version="1.0"?>
<package format="2">
  <name>objsearch_models</name>
  <version>0.1.0</version>
  <description>The object-search project's own robot, object models and textures (package://objsearch_models/...).</description>
  <maintainer email="objsearch@example.org">objsearch</maintainer>
  <license>BSD-3-Clause</license>
</package>

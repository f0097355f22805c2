"""Packaging of worldmodel_node (ament_python): colcon builds it into lib/worldmodel_node/."""

from setuptools import find_packages, setup

PACKAGE = 'worldmodel_node'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='Soccer agent developers',
    maintainer_email='soccer-agent@example.com',
    description='World model: dataclass, validation, tracking, features, world-model node, '
                'field view.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'worldmodel_node = worldmodel_node.node:main',
            'field_view = worldmodel_node.field_view:main',
        ],
    },
)

"""Packaging of soccer_bringup (ament_python): colcon builds it into lib/soccer_bringup/."""

from setuptools import find_packages, setup

PACKAGE = 'soccer_bringup'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
        ('share/' + PACKAGE + '/config', ['config/fastdds.xml']),
        ('share/' + PACKAGE + '/launch', ['launch/soccer.launch.py']),
    ],
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='Soccer agent developers',
    maintainer_email='soccer-agent@example.com',
    description='Bring-up of the soccer agent graph: demo, launchers, and a ros2 command subset.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'demo = soccer_bringup.demo:main',
            'soccer = soccer_bringup.launcher:main',
            'bench = soccer_bringup.bench:main',
            'render_bag = soccer_bringup.bag.render:main',
            'bag_bench = soccer_bringup.bag.bench:main',
            'ros2 = soccer_bringup.cli.main:main',
        ],
    },
)
